// geodesc.Extractor: the library's FeatureExtractor (SIFT keypoints -> patches
// -> network) with Python arguments. The GIL is released while it runs; a
// mutex keeps one call at a time per Extractor (FeatureExtractor keeps the
// last call's timings), so threads may share one.
#include <pybind11/stl.h>

#include <filesystem>
#include <mutex>
#include <tuple>

#include "bindings.h"
#include "describe/feature_extractor.h"
#include "describe/patch_describer.h"
#include "describe/quantize.h"
#include "features/patch_sampler.h"
#include "network/frame_network.h"
#include "util/error.h"

namespace geodesc::python {

namespace {

class Extractor {
 public:
  Extractor(const std::optional<std::string>& model, int max_keypoints, const std::string& device,
            const std::string& precision, bool quantize, const std::string& descriptor, bool upright, int batch_size,
            int dims, const std::optional<std::string>& pca, bool view_synthesis, int view_keypoints,
            bool affine_shape, int domain_pooling, double pooling_step, const std::string& frames) {
    ExtractionOptions o;
    o.kind = ParseDescriptorKind(descriptor);
    o.model_path = model.value_or("");
    o.detector.max_keypoints = max_keypoints;
    o.quantize = quantize;
    o.network.batch_size = batch_size;
    o.network.device = ParseDevice(device);
    o.network.precision = ParsePrecision(precision);
    o.dims = dims;
    o.pca_path = pca.value_or("");
    o.view_synthesis = view_synthesis;
    o.views.max_keypoints_per_view = view_keypoints;
    // upright= and affine_shape= are frames="upright" and frames="baumberg".
    o.frames.method = ParseFrameMethod(frames);
    Check(!(upright && affine_shape), "upright and affine_shape are two frames values; give one");
    if (upright || affine_shape) {
      const FrameMethod alias = upright ? FrameMethod::kUpright : FrameMethod::kBaumberg;
      Check(o.frames.method == FrameMethod::kDefault || o.frames.method == alias,
            std::string(upright ? "upright" : "affine_shape") + "=True is frames=\"" + FrameMethodName(alias) +
                "\", and frames=\"" + frames + "\" was given");
      o.frames.method = alias;
    }    o.pooling.sizes = domain_pooling;
    o.pooling.step_log2 = pooling_step;
    o.Check();
    // The model file is read once here only to raise OSError for a missing
    // or damaged file (every other construction error is a ValueError).
    if (o.kind == DescriptorKind::kGeoDesc) {
      const std::string path = o.model_path.empty() ? DefaultModelPath() : o.model_path;
      if (path.empty()) throw FileError("no model file: the shipped models/geodesc.gdm was not found (set GEODESC_MODEL or pass model=)");
      WithFileErrors([&] { ReadModelFile(path); });
    }
    // Missing frame network weights are a missing file too.
    FrameOptions frames_run = o.frames;
    frames_run.method = ResolvedFrameMethod(o);
    for (auto [uses, kind] : {std::pair{UsesAffNet(frames_run.method), FrameNetworkKind::kAffNet},
                              std::pair{UsesOriNet(frames_run.method), FrameNetworkKind::kOriNet}}) {
      const std::string path = FrameWeightsPath(frames_run, kind);
      if (uses && !std::filesystem::is_regular_file(path))
        throw FileError(path + ": frame network weights not found (" + FrameWeightsHint(frames_run) + ")");
    }
    py::gil_scoped_release release;
    extractor_ = std::make_unique<FeatureExtractor>(o);
  }

  FeatureSet Extract(const py::object& image) {
    py::object keep;
    const cv::Mat gray = GrayImage(image, &keep);
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    return extractor_->Extract(gray);
  }

  FeatureSet Describe(const py::object& image, const py::object& keypoints) {
    py::object keep;
    const cv::Mat gray = GrayImage(image, &keep);
    const Keypoints k = KeypointsFrom(keypoints);
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    return extractor_->Describe(gray, k);
  }

  py::array DescribePatches(const py::object& patches, bool input_blur) {
    const DescriptorNetwork* network = extractor_->network();
    if (!network) throw py::value_error("describe_patches needs a GeoDesc extractor (descriptor='geodesc')");
    if (extractor_->options().dims > 0) throw py::value_error("describe_patches gives the full descriptors: dims applies to extract() and describe()");
    const int size = network->model().patch_size;
    if (!py::isinstance<py::array>(patches)) throw py::value_error("patches must be an N x 32 x 32 NumPy array");
    auto a = py::reinterpret_borrow<py::array>(patches);
    if (!py::isinstance<py::array_t<uint8_t>>(a) && !py::isinstance<py::array_t<float>>(a))
      throw py::value_error("patches must be uint8 or float32 (0..255), not " + std::string(py::str(a.dtype())));
    if (a.ndim() != 3 || a.shape(1) != size || a.shape(2) != size)
      throw py::value_error("patches must be N x " + std::to_string(size) + " x " + std::to_string(size) +
                            ", not of shape " + std::string(py::str(py::tuple(a.attr("shape")))));
    // The network's input is standardised floats: one copy, standardised in place.
    auto floats = CheckedArray<float, py::array::c_style | py::array::forcecast>(a, "patches");
    const size_t count = static_cast<size_t>(a.shape(0)), area = static_cast<size_t>(size) * size;
    std::vector<float> input(floats.data(), floats.data() + count * area);
    cv::Mat descriptors(static_cast<int>(count), network->model().descriptor_dim, CV_32F);
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      if (input_blur) BlurPatches(input.data(), count, size, ModelInputBlur(network->model()));
      StandardizePatches(input.data(), count, size);
      if (count > 0) network->Describe(input.data(), count, descriptors.ptr<float>());
      if (extractor_->options().quantize) descriptors = QuantizeDescriptors(descriptors);
    }
    if (descriptors.type() == CV_8U) {
      py::array_t<uint8_t> out({static_cast<py::ssize_t>(count), static_cast<py::ssize_t>(descriptors.cols)});
      std::copy(descriptors.data, descriptors.data + descriptors.total(), out.mutable_data());
      return std::move(out);
    }
    py::array_t<float> out({static_cast<py::ssize_t>(count), static_cast<py::ssize_t>(descriptors.cols)});
    std::copy(descriptors.ptr<float>(), descriptors.ptr<float>() + descriptors.total(), out.mutable_data());
    return std::move(out);
  }

  const FeatureExtractor& impl() const { return *extractor_; }

 private:
  std::unique_ptr<FeatureExtractor> extractor_;
  std::mutex mutex_;
};

}  // namespace

void RegisterExtractor(py::module_& m) {
  py::class_<Extractor>(m, "Extractor", R"doc(
Image -> features: SIFT keypoints, scale- and rotation-normalised 32 x 32
patches, the GeoDesc network (the same code and defaults as `geodesc extract`).

Extractor(model=None, max_keypoints=8192, device="auto", precision="auto",
          quantize=False, descriptor="geodesc", upright=False, batch_size=512,
          dims=0, pca=None, view_synthesis=False, view_keypoints=2048,
          affine_shape=False, domain_pooling=1, pooling_step=0.25, frames="default")
  model          path of a .gdm model file; None: the shipped models/geodesc.gdm
                 (or $GEODESC_MODEL). With descriptor="tfeat": TFeat's weights.
  max_keypoints  keypoint budget, largest first (0: none, -1: all)
  device         "auto" (a CUDA GPU if there is one), "cpu" or "cuda"
  precision      "auto" (bf16 on CPUs with AVX512_BF16), "fp32" or "bf16"
  quantize       uint8 descriptors (floor(128 f + 128), saturated)
  descriptor     "geodesc", "sift", "rootsift", "dspsift" or "tfeat" (the baselines, same keypoints)
  dims           GeoDesc: project onto this many PCA directions (64, 32), renormalised
                 (0: all 128); the PCA is `pca` or the model's side file MODEL.pca
                 (`geodesc train-pca`)
  view_synthesis extreme viewpoints (ASIFT; `geodesc extract --view-synthesis`): also
                 detect and describe in 17 synthetic views (tilts sqrt 2, 2, 2 sqrt 2)
                 and add their keypoints, mapped back into the image, less duplicates
                 of those already there; several times slower
  view_keypoints the keypoint budget of each synthetic view
  frames         each keypoint's patch frame (`geodesc extract --frames`): "default"
                 ("ours-affnet" for geodesc, chosen on the validation scenes; "sift"
                 for the other descriptors), "sift" (its
                 orientation), "upright", "baumberg" (affine shape iteration), "orinet",
                 "affnet" (AffNet's shape, SIFT's orientation), "affnet+orinet" (the
                 published weights, from $GEODESC_FRAME_WEIGHTS or ../shared/models), or
                 "ours-orinet", "ours-affnet", "ours" (the project's own networks, from
                 models/frames/ or $GEODESC_OWN_FRAME_WEIGHTS); other than sift and
                 upright for geodesc and tfeat
  upright        the same as frames="upright"
  affine_shape   the same as frames="baumberg"
  domain_pooling geodesc, tfeat: each descriptor the renormalised mean over this
                 many windows, sigmas 2^pooling_step apart (`geodesc extract --domain-pooling`)
  pooling_step   log2 of the ratio between neighbouring windows (`--pooling-step`)
Raises OSError for a missing or damaged model file, ValueError for bad options.
Calls release the GIL; one call at a time runs per Extractor.
)doc")
      .def(py::init<const std::optional<std::string>&, int, const std::string&, const std::string&, bool,
                    const std::string&, bool, int, int, const std::optional<std::string>&, bool, int, bool, int, double,
                    const std::string&>(),
           py::arg("model") = py::none(), py::arg("max_keypoints") = 8192, py::arg("device") = "auto",
           py::arg("precision") = "auto", py::arg("quantize") = false, py::arg("descriptor") = "geodesc",
           py::arg("upright") = false, py::arg("batch_size") = 512, py::arg("dims") = 0,
           py::arg("pca") = py::none(), py::arg("view_synthesis") = false, py::arg("view_keypoints") = 2048,
           py::arg("affine_shape") = false, py::arg("domain_pooling") = 1, py::arg("pooling_step") = DomainPoolingOptions{}.step_log2,
           py::arg("frames") = "default")
      .def("extract", &Extractor::Extract, py::arg("image"), R"doc(
Detects and describes an image.

image: H x W uint8 (gray) or H x W x 3 uint8 (BGR, as cv2.imread gives; converted
to gray as the CLI converts image files), at least 16 x 16 pixels.
Returns Features: keypoints N x 4 float32 (x, y, scale, orientation), scores N
float32, descriptors N x 128 float32 (uint8 with quantize=True).
Raises ValueError for a wrong dtype or shape or an empty image.
)doc")
      .def("describe", &Extractor::Describe, py::arg("image"), py::arg("keypoints"), R"doc(
Describes keypoints a user brings (another detector's, a COLMAP model's).

image: as for extract(). keypoints: a list of cv2.KeyPoint (size = 2 sigma,
angle in degrees), an N x 4 float array (x, y, scale = sigma in pixels,
orientation in radians), an N x 6 one (x, y and the affine frame a11, a12, a21,
a22, as Features.affine gives it), or a Features object. Their frames are used as
given (the frame stage does not run).
Returns Features with these keypoints in this order (scores 0 for arrays).
)doc")
      .def("describe_patches", &Extractor::DescribePatches, py::arg("patches"), py::arg("input_blur") = true, R"doc(
Describes patches cut elsewhere: N x 32 x 32, uint8 or float32 intensities
0..255 (each is standardised to zero mean, unit deviation, as the extractor's
own crops are). Returns N x 128 float32 unit rows (uint8 with quantize=True).
By default each patch is first blurred to the blur of the model's training
patches (32 level_blur / k pixels, from the model file: 1.51 for the shipped
model), which patches cut elsewhere (HPatches' 65 x 65 resized, say) are
sharper than; the extractor's own crops are cut at that blur already.
input_blur=False feeds them as they are (patches cut as the model's training
patches were, e.g. at the scale-space level of blur sigma, k = window_k).
GeoDesc extractors only.
)doc")
      .def_property_readonly("model_id", [](const Extractor& e) {
        const DescriptorNetwork* n = e.impl().network();
        return n ? n->model().id : std::string();
      }, "the model file's checksum, as feature files record it ('' for SIFT)")
      .def_property_readonly("window_k", [](const Extractor& e) { return e.impl().window_k(); },
                             "the crop window in keypoint sigmas (0 for SIFT)")
      .def_property_readonly("descriptor", [](const Extractor& e) {
        return std::string(DescriptorKindName(e.impl().options().kind));
      })
      .def_property_readonly("backend", [](const Extractor& e) {
        const DescriptorNetwork* n = e.impl().network();
        return n ? n->device_name() + ", " + n->backend_name() : std::string("opencv");
      }, "where and how the network runs, e.g. 'cpu, optimised fp32'")
      .def_property_readonly("timings", [](const Extractor& e) {
        const ExtractionTimings& t = e.impl().timings();
        py::dict d;
        d["detection"] = t.detection;
        d["frames"] = t.frames;
        d["pyramid"] = t.pyramid;
        d["cropping"] = t.cropping;
        d["inference"] = t.inference;
        return d;
      }, "seconds per stage of the last extract()/describe() call");
}

}  // namespace geodesc::python
