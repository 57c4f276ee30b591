// The parts of the Python module, one Register* per file, and the argument
// conversions they share. Conventions (kornia's and OpenCV-Python's): images
// are H x W uint8 (gray) or H x W x 3 uint8 (BGR) NumPy arrays; keypoints are
// N x 4 float32 rows (x, y, scale, orientation), x, y in OpenCV's pixel
// convention, scale the Gaussian sigma in pixels, orientation in radians.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

#include "features/feature_set.h"
#include "matching/matcher.h"
#include "matching/pair_matcher.h"
#include "util/error.h"

namespace geodesc::python {

namespace py = pybind11;

// A failed file operation (a missing model file, an unwritable output):
// raised in Python as OSError with the library's message. Every other
// geodesc::Error becomes ValueError.
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs `f`, turning the library's errors into FileError.
template <typename F>
auto WithFileErrors(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error& e) {
    throw FileError(e.what());
  }
}

// Raises MemoryError (naming `what`) when a copy of `count` elements of
// `item_size` bytes would not fit in the machine's memory: a broadcast or
// stride-0 view of 10^12 elements costs nothing until it is copied, and the
// copy is refused before it allocates (with overcommit, it would be killed).
void CheckCopyFits(py::ssize_t count, size_t item_size, const std::string& what);

// `a` as an array_t<T, Flags>: `a` itself where it already is one, else a copy
// (a strided view, or another dtype with forcecast). Raises MemoryError where
// the copy would not fit, else the error NumPy raised making it (array_t's
// object constructor throws it; array_t::ensure would give a null array).
template <typename T, int Flags = py::array::c_style>
py::array_t<T, Flags> CheckedArray(const py::array& a, const std::string& what) {
  if (!py::array_t<T, Flags>::check_(a)) CheckCopyFits(a.size(), sizeof(T), what);
  return py::array_t<T, Flags>(py::reinterpret_borrow<py::object>(a));
}

// One value of T for each of `count` matches (a distance, an inlier flag)
// from a 1-d array or a sequence, converted as NumPy converts; raises
// ValueError "<what> must <wanted> per match" for anything else. An array's
// length is checked before it is converted: a huge view is never copied.
constexpr int kPerMatchFlags = py::array::c_style | py::array::forcecast;
template <typename T>
py::array_t<T, kPerMatchFlags> PerMatchArray(const py::handle& values, size_t count, const std::string& what,
                                             const std::string& wanted) {
  const py::array given = py::isinstance<py::array>(values) ? py::reinterpret_borrow<py::array>(values)
                                                            : py::array_t<T, kPerMatchFlags>::ensure(values);
  if (!given || given.ndim() != 1 || static_cast<size_t>(given.shape(0)) != count)
    throw py::value_error(what + " must " + wanted + " per match");
  return CheckedArray<T, kPerMatchFlags>(given, what);
}

// `image` as an 8-bit one-channel Mat for extraction: H x W uint8 is used in
// place (no copy when C-contiguous), H x W x 3 BGR / x 4 BGRA is converted to
// gray as the CLI converts decoded files. `keep` receives the array the Mat
// points into (it must outlive the Mat). Raises ValueError for anything else.
cv::Mat GrayImage(const py::handle& image, py::object* keep);
// `image` for drawing: H x W or H x W x 3 uint8, in place (kept in `keep`).
cv::Mat DisplayImage(const py::handle& image, py::object* keep);
// Keypoints from an N x 4 float array (x, y, scale, orientation), an N x 6
// one (x, y and the affine frame a11, a12, a21, a22, as Features.affine), a
// list of cv2.KeyPoint, or a Features object.
Keypoints KeypointsFrom(const py::handle& keypoints);
// N x D float32 (used in place) or uint8 (de-quantised) descriptors, or a
// Features object's; float32 unit rows either way.
cv::Mat FloatDescriptorsFrom(const py::handle& descriptors, py::object* keep);
// A read-only NumPy view of `data` (shape and byte strides as NumPy takes
// them), kept alive by `owner`: the library's own arrays, not copied.
template <typename T>
py::array ReadOnlyView(const void* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
                       const py::object& owner) {
  py::array view(py::dtype::of<T>(), std::move(shape), std::move(strides), data, owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

// A ratio= argument as RatioTestOptions (matching/pair_matcher.h), the CLI's
// rule: None, the descriptor's own ratio; False, no ratio test; a number, a
// threshold in (0, 1). ValueError for anything else (0, 1 or more, NaN, True).
RatioTestOptions RatioFrom(const py::handle& ratio);

// M x 2 int64 indices and M float32 distances.
py::tuple MatchesToArrays(const std::vector<Match>& matches);
// Matches from M x 2 integer indices (distances 0 where not given).
std::vector<Match> MatchesFrom(const py::handle& indices, const py::handle& distances);

void RegisterFeatures(py::module_& m);
void RegisterFrames(py::module_& m);
void RegisterExtractor(py::module_& m);
void RegisterMatching(py::module_& m);
void RegisterModel(py::module_& m);
void RegisterOutputs(py::module_& m);
void RegisterSharding(py::module_& m);

}  // namespace geodesc::python
