// The conversions between NumPy arrays and the library's types that every
// part of the module shares (bindings.h).
#include <unistd.h>

#include <climits>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "bindings.h"

#include <cmath>

#include "features/patch_sampler.h"
#include "features/sift_detector.h"
#include "image/image_io.h"
#include "util/error.h"

namespace geodesc::python {

namespace {

std::string TypeName(const py::handle& h) { return py::str(py::type::of(h).attr("__name__")); }

std::string DtypeName(const py::array& a) { return py::str(a.dtype()); }

double PhysicalMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return HUGE_VAL;  // unknown: NumPy's allocation decides
  return static_cast<double>(pages) * static_cast<double>(page);
}

// The array's length along `axis` as the int OpenCV counts in; ValueError
// beyond it (checked before any copy, which could be made but not used).
int IntExtent(const py::array& a, int axis, const std::string& what) {
  if (a.shape(axis) > INT_MAX)
    throw py::value_error(what + ": " + std::to_string(a.shape(axis)) + " along axis " + std::to_string(axis) +
                          ", more than OpenCV's 2^31 - 1");
  return static_cast<int>(a.shape(axis));
}

// An H x W (x C) uint8 array as a Mat over its memory; C in `channels`.
cv::Mat ImageMat(const py::handle& image, py::object* keep, std::initializer_list<int> channels) {
  if (!py::isinstance<py::array>(image))
    throw py::value_error("image must be a NumPy array (H x W uint8 gray or H x W x 3 uint8 BGR), not " +
                          TypeName(image));
  auto a = py::reinterpret_borrow<py::array>(image);
  if (!py::isinstance<py::array_t<uint8_t>>(a))
    throw py::value_error("image must be uint8, not " + DtypeName(a));
  // At most 4 channels (BGRA): a larger count is refused here, whatever its size.
  const int c = a.ndim() == 2 ? 1 : a.ndim() == 3 && a.shape(2) <= 4 ? static_cast<int>(a.shape(2)) : 0;
  if (std::find(channels.begin(), channels.end(), c) == channels.end())
    throw py::value_error("image must be H x W (gray) or H x W x 3 (BGR), not of shape " +
                          std::string(py::str(py::tuple(a.attr("shape")))));
  if (a.size() == 0) throw py::value_error("image is empty");
  const int rows = IntExtent(a, 0, "image"), cols = IntExtent(a, 1, "image");
  // A copy only for a strided view (e.g. a crop taken with a step).
  auto contiguous = CheckedArray<uint8_t>(a, "image");
  *keep = contiguous;
  // const_cast: the library only reads it (a read-only array is fine).
  return cv::Mat(rows, cols, CV_8UC(c), const_cast<uint8_t*>(contiguous.data()));
}

}  // namespace

void CheckCopyFits(py::ssize_t count, size_t item_size, const std::string& what) {
  const double bytes = static_cast<double>(count) * static_cast<double>(item_size), memory = PhysicalMemoryBytes();
  if (bytes <= memory) return;
  std::ostringstream message;
  message << std::fixed << std::setprecision(1) << what << ": a copy of " << count << " elements ("
          << bytes / 1e9 << " GB) does not fit in memory (" << memory / 1e9 << " GB)";
  PyErr_SetString(PyExc_MemoryError, message.str().c_str());
  throw py::error_already_set();
}

cv::Mat GrayImage(const py::handle& image, py::object* keep) {
  cv::Mat gray = ToGray8(ImageMat(image, keep, {1, 3, 4}));
  CheckImageSize(gray, "image");
  return gray;
}

cv::Mat DisplayImage(const py::handle& image, py::object* keep) { return ImageMat(image, keep, {1, 3}); }

Keypoints KeypointsFrom(const py::handle& keypoints) {
  if (py::isinstance<FeatureSet>(keypoints)) return keypoints.cast<const FeatureSet&>().keypoints;
  Keypoints out;
  if (py::isinstance<py::array>(keypoints)) {
    auto a = py::reinterpret_borrow<py::array>(keypoints);
    if (a.dtype().kind() != 'f') throw py::value_error("keypoints must be a float array, not " + DtypeName(a));
    if (a.ndim() != 2 || (a.shape(1) != 4 && a.shape(1) != 6))
      throw py::value_error("keypoints must be N x 4 (x, y, scale, orientation) or N x 6 (x, y, a11, a12, a21, a22: "
                            "an affine frame), not of shape " +
                            std::string(py::str(py::tuple(a.attr("shape")))));
    const int cols = static_cast<int>(a.shape(1));
    auto rows = CheckedArray<float, py::array::c_style | py::array::forcecast>(a, "keypoints");
    const float* p = rows.data();
    out.resize(static_cast<size_t>(rows.shape(0)));
    for (size_t i = 0; i < out.size(); ++i, p += cols) {
      out[i].x = p[0];
      out[i].y = p[1];
      if (cols == 4) {
        out[i].scale = p[2];
        out[i].orientation = p[3];
      } else {
        const double det = static_cast<double>(p[2]) * p[5] - static_cast<double>(p[3]) * p[4];
        if (!(det > 0) || !std::isfinite(det))
          throw py::value_error("keypoint " + std::to_string(i) + ": its affine frame must have a positive determinant");
        SetKeypointFrame({p[2], p[3], p[4], p[5]}, &out[i]);
      }
    }
  } else if (py::isinstance<py::sequence>(keypoints) && !py::isinstance<py::str>(keypoints)) {
    for (const py::handle& k : keypoints.cast<py::sequence>()) {  // cv2.KeyPoint
      if (!py::hasattr(k, "pt") || !py::hasattr(k, "size") || !py::hasattr(k, "angle"))
        throw py::value_error("keypoints must be cv2.KeyPoint objects, not " + TypeName(k));
      const auto pt = k.attr("pt").cast<std::pair<float, float>>();
      cv::KeyPoint cv_kp(pt.first, pt.second, k.attr("size").cast<float>(), k.attr("angle").cast<float>(),
                         py::getattr(k, "response", py::float_(0.0)).cast<float>(),
                         py::getattr(k, "octave", py::int_(0)).cast<int>());
      out.push_back(FromCvKeyPoint(cv_kp));
    }
  } else {
    throw py::value_error("keypoints must be an N x 4 float array or a list of cv2.KeyPoint, not " +
                          TypeName(keypoints));
  }
  // Cropping sizes its scale space by the keypoint scales: a zero, negative
  // or non-finite one has no patch.
  for (size_t i = 0; i < out.size(); ++i) {
    const Keypoint& k = out[i];
    if (!std::isfinite(k.x) || !std::isfinite(k.y) || !std::isfinite(k.orientation) || !std::isfinite(k.scale) ||
        k.scale <= 0)
      throw py::value_error("keypoint " + std::to_string(i) + ": coordinates must be finite and scale > 0");
  }
  return out;
}

cv::Mat FloatDescriptorsFrom(const py::handle& descriptors, py::object* keep) {
  if (py::isinstance<FeatureSet>(descriptors)) return FloatDescriptors(descriptors.cast<const FeatureSet&>());
  if (!py::isinstance<py::array>(descriptors))
    throw py::value_error("descriptors must be an N x D NumPy array, not " + TypeName(descriptors));
  auto a = py::reinterpret_borrow<py::array>(descriptors);
  const bool is_float = py::isinstance<py::array_t<float>>(a), is_u8 = py::isinstance<py::array_t<uint8_t>>(a);
  if (!is_float && !is_u8) throw py::value_error("descriptors must be float32 or uint8, not " + DtypeName(a));
  if (a.ndim() != 2)
    throw py::value_error("descriptors must be N x D, not of shape " + std::string(py::str(py::tuple(a.attr("shape")))));
  const int rows = IntExtent(a, 0, "descriptors"), cols = IntExtent(a, 1, "descriptors");
  if (is_float) {
    auto c = CheckedArray<float>(a, "descriptors");
    *keep = c;
    return cv::Mat(rows, cols, CV_32F, const_cast<float*>(c.data()));  // read only
  }
  auto c = CheckedArray<uint8_t>(a, "descriptors");
  return FloatDescriptors(cv::Mat(rows, cols, CV_8U, const_cast<uint8_t*>(c.data())));  // a new float matrix
}

py::tuple MatchesToArrays(const std::vector<Match>& matches) {
  py::array_t<int64_t> indices({static_cast<py::ssize_t>(matches.size()), py::ssize_t{2}});
  py::array_t<float> distances(static_cast<py::ssize_t>(matches.size()));
  auto idx = indices.mutable_unchecked<2>();
  auto dist = distances.mutable_unchecked<1>();
  for (size_t i = 0; i < matches.size(); ++i) {
    idx(i, 0) = matches[i].a;
    idx(i, 1) = matches[i].b;
    dist(i) = matches[i].distance;
  }
  return py::make_tuple(indices, distances);
}

std::vector<Match> MatchesFrom(const py::handle& indices, const py::handle& distances) {
  if (!py::isinstance<py::array>(indices)) throw py::value_error("matches must be an M x 2 integer array");
  auto a = py::reinterpret_borrow<py::array>(indices);
  if (a.dtype().kind() != 'i' && a.dtype().kind() != 'u')
    throw py::value_error("matches must be integer indices, not " + DtypeName(a));
  if (a.ndim() != 2 || a.shape(1) != 2) throw py::value_error("matches must be M x 2 (index in A, index in B)");
  auto rows = CheckedArray<int64_t, py::array::c_style | py::array::forcecast>(a, "matches");
  std::vector<Match> out(static_cast<size_t>(rows.shape(0)));
  const bool with_distances = !distances.is_none();
  const auto d = with_distances ? PerMatchArray<float>(distances, out.size(), "distances", "have one value")
                                : py::array_t<float, kPerMatchFlags>();  // empty, not null
  for (size_t i = 0; i < out.size(); ++i) {
    const int64_t ia = rows.at(i, 0), ib = rows.at(i, 1);
    if (ia < 0 || ib < 0 || ia > UINT32_MAX || ib > UINT32_MAX)
      throw py::value_error("match " + std::to_string(i) + ": negative or too large index");
    out[i] = {static_cast<uint32_t>(ia), static_cast<uint32_t>(ib), with_distances ? d.at(i) : 0.0f};
  }
  return out;
}

}  // namespace geodesc::python
