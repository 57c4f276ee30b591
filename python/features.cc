// geodesc.Features: one image's keypoints and descriptors, the library's
// FeatureSet itself; its arrays are read-only NumPy views of the library's
// memory (nothing is copied), valid as long as the Features object is.
#include <cstddef>

#include "bindings.h"
#include "features/feature_file.h"
#include "features/patch_sampler.h"
#include "features/sift_detector.h"

namespace geodesc::python {

// The N x 4 view relies on x, y, scale, orientation being adjacent floats (the
// stride is the whole Keypoint, affine shape included).
static_assert(offsetof(Keypoint, y) == 4 && offsetof(Keypoint, scale) == 8 && offsetof(Keypoint, orientation) == 12 &&
              offsetof(Keypoint, response) == 16 && sizeof(Keypoint) == 36);

namespace {

py::array KeypointArray(const py::object& self) {
  const FeatureSet& f = self.cast<const FeatureSet&>();
  const void* data = f.keypoints.empty() ? nullptr : &f.keypoints[0].x;
  return ReadOnlyView<float>(data, {static_cast<py::ssize_t>(f.size()), 4}, {sizeof(Keypoint), sizeof(float)}, self);
}

py::array ScoreArray(const py::object& self) {
  const FeatureSet& f = self.cast<const FeatureSet&>();
  const void* data = f.keypoints.empty() ? nullptr : &f.keypoints[0].response;
  return ReadOnlyView<float>(data, {static_cast<py::ssize_t>(f.size())}, {sizeof(Keypoint)}, self);
}

// N x 2 x 2: each keypoint's frame, scale * KeypointFrame (a copy).
py::array AffineArray(const FeatureSet& f) {
  py::array_t<float> out({static_cast<py::ssize_t>(f.size()), py::ssize_t{2}, py::ssize_t{2}});
  float* p = out.mutable_data();
  for (const Keypoint& kp : f.keypoints) {
    const PatchFrame a = ScaledKeypointFrame(kp);
    *p++ = a.a, *p++ = a.b, *p++ = a.c, *p++ = a.d;
  }
  return out;
}

py::array DescriptorArray(const py::object& self) {
  const FeatureSet& f = self.cast<const FeatureSet&>();
  const int cols = f.descriptors.empty() ? 128 : f.descriptors.cols;
  const std::vector<py::ssize_t> shape = {static_cast<py::ssize_t>(f.size()), cols};
  const void* data = f.descriptors.empty() ? nullptr : f.descriptors.data;
  if (f.quantized())
    return ReadOnlyView<uint8_t>(data, shape, {static_cast<py::ssize_t>(f.descriptors.step[0]), 1}, self);
  return ReadOnlyView<float>(data, shape, {static_cast<py::ssize_t>(f.descriptors.step[0]), sizeof(float)}, self);
}

}  // namespace

void RegisterFeatures(py::module_& m) {
  py::class_<FeatureSet>(m, "Features", R"doc(
One image's features, as Extractor.extract() returns them.

Attributes (read-only NumPy views, valid while this object lives):
  keypoints    N x 4 float32: x, y (pixels; the centre of the top-left pixel is
               (0, 0), as in OpenCV), scale (Gaussian sigma, pixels),
               orientation (radians, image axes)
  scores       N float32: the SIFT detector's response
  descriptors  N x 128 float32 unit rows, or uint8 (quantize=True)
  image_size   (width, height)
  descriptor   'geodesc', 'sift', 'rootsift', 'dspsift' or 'tfeat'
  model_id     the model file's checksum ('' for SIFT)
  affine       N x 2 x 2 float32: each keypoint's full frame (scale times its
               rotation, or its affine frame), patch directions to image directions
  pooling_windows, pooling_step, frames, affine_shape
               how the patches were described (domain_pooling, pooling_step,
               frames of the Extractor, affine_shape True for the affine frame
               methods; 1, 0.0, 'sift', False for SIFT); match()
               refuses features described differently

Unpacks as a tuple: keypoints, scores, descriptors = features.
)doc")
      .def_property_readonly("keypoints", &KeypointArray)
      .def_property_readonly("scores", &ScoreArray)
      .def_property_readonly("descriptors", &DescriptorArray)
      .def_property_readonly("image_size", [](const FeatureSet& f) { return py::make_tuple(f.image_width, f.image_height); })
      .def_property_readonly("descriptor", [](const FeatureSet& f) { return std::string(DescriptorKindName(f.kind)); })
      .def_property_readonly("model_id", [](const FeatureSet& f) { return f.model_id; })
      .def_property_readonly("quantized", &FeatureSet::quantized)
      .def_property_readonly("pooling_windows", [](const FeatureSet& f) { return f.description.pooling_windows; })
      .def_property_readonly("pooling_step", [](const FeatureSet& f) { return f.description.pooling_step; })
      .def_property_readonly("affine_shape", [](const FeatureSet& f) { return IsAffine(f.description.frames); })
      .def_property_readonly("frames", [](const FeatureSet& f) { return std::string(FrameMethodName(f.description.frames)); })
      .def_property_readonly("affine", &AffineArray,
                             "N x 2 x 2 float32: each keypoint's frame, from patch directions (u right, v down) "
                             "to image directions, scaled by its sigma (kornia's LAF without the centre); "
                             "sigma times the rotation by its orientation for a circular frame")
      .def("__len__", &FeatureSet::size, "the number of keypoints N")
      .def("__iter__", [](const py::object& self) {
        return py::iter(py::make_tuple(KeypointArray(self), ScoreArray(self), DescriptorArray(self)));
      })
      .def("__repr__", [](const FeatureSet& f) {
        return "<geodesc.Features " + std::to_string(f.size()) + " " + DescriptorKindName(f.kind) + " keypoints, " +
               (f.quantized() ? "uint8" : "float32") + ", " + std::to_string(f.image_width) + "x" +
               std::to_string(f.image_height) + ">";
      })
      .def("to_cv_keypoints", [](const FeatureSet& f) {
        py::object make = py::module_::import("cv2").attr("KeyPoint");
        py::list out;
        for (const Keypoint& k : f.keypoints) {
          const cv::KeyPoint c = ToCvKeyPoint(k);
          out.append(make(c.pt.x, c.pt.y, c.size, c.angle, c.response, c.octave));
        }
        return out;
      }, "The keypoints as a list of cv2.KeyPoint (size = 2 sigma, angle in degrees); needs cv2.")
      .def("save", [](const FeatureSet& f, const std::string& path) { WithFileErrors([&] { WriteFeatureFile(path, f); }); },
           py::arg("path"), "Writes a .gdf feature file, as `geodesc extract --out` does (docs/FILE_FORMATS.md).");
  m.def("read_features", [](const std::string& path) { return WithFileErrors([&] { return ReadFeatureFile(path); }); },
        py::arg("path"), "Reads a .gdf feature file (`geodesc extract --out`) into a Features object; OSError if it "
        "is missing or damaged.");
}

}  // namespace geodesc::python
