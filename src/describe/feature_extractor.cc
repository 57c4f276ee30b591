#include "describe/feature_extractor.h"

#include "describe/dsp_sift.h"
#include "describe/quantize.h"
#include "features/descriptor_pca.h"
#include "describe/sift_descriptor.h"
#include "describe/view_synthesis.h"
#include "network/tfeat.h"
#include "image/scale_space.h"
#include "matching/pair_matcher.h"
#include "util/error.h"
#include "util/timer.h"

#include <filesystem>

namespace geodesc {

void ExtractionOptions::Check() const {
  detector.Check();
  network.Check();
  geodesc::Check(dims >= 0 && dims <= 128, "--dims must be in [0, 128] (0: the full descriptors)");
  geodesc::Check(max_image_pixels >= 1, "--max-image-pixels must be >= 1");
  geodesc::Check(dims == 0 || kind == DescriptorKind::kGeoDesc, "--dims (PCA) applies to --descriptor geodesc only");
  geodesc::Check(dims > 0 || pca_path.empty(), "--pca needs --dims");
  if (view_synthesis) views.Check();
  pooling.Check();
  geodesc::Check(pooling.sizes == 1 || IsLearned(kind),
                 "--domain-pooling needs a patch descriptor (geodesc or tfeat); --descriptor dspsift is SIFT's");
  frames.Check();
  const FrameMethod method = ResolvedFrameMethod(*this);
  geodesc::Check(method == FrameMethod::kSift || method == FrameMethod::kUpright || IsLearned(kind),
                 std::string("--frames ") + FrameMethodName(method) +
                     " needs a patch descriptor (geodesc or tfeat): OpenCV's SIFT descriptors take only their own "
                     "frames");
}

FrameMethod DefaultFrameMethod(DescriptorKind kind) {
  return kind == DescriptorKind::kGeoDesc ? FrameMethod::kOursAffNet : FrameMethod::kSift;
}

FrameMethod ResolvedFrameMethod(const ExtractionOptions& options) {
  const FrameMethod m = options.frames.method;
  if ((m == FrameMethod::kSift || m == FrameMethod::kDefault) && options.detector.upright) return FrameMethod::kUpright;
  return m == FrameMethod::kDefault ? DefaultFrameMethod(options.kind) : m;
}

DescriptorPca LoadModelPca(const std::string& pca_path, const std::string& model_path, const ModelFile& model) {
  const std::string path = pca_path.empty() ? DefaultPcaPath(model_path) : pca_path;
  std::error_code ec;
  Check(std::filesystem::exists(path, ec),
        path + ": no PCA for this model (geodesc train-pca --images TRAINING_IMAGES... writes it)");
  DescriptorPca pca = ReadDescriptorPca(path);
  Check(pca.model_id == model.id, path + ": fitted on the descriptors of model " + pca.model_id + ", not of " +
                                      model.id + " (run geodesc train-pca for this model)");
  Check(pca.input_dim == model.descriptor_dim, path + ": its input dimension differs from the model's");
  return pca;
}

FeatureExtractor::FeatureExtractor(const ExtractionOptions& options) : options_(options) {
  options.Check();
  options_.frames.method = ResolvedFrameMethod(options);
  if (options_.frames.method == FrameMethod::kUpright || UsesOriNet(options_.frames.method))
    options_.detector.upright = true;
  frames_ = std::make_unique<FrameEstimator>(options_.frames, options.network);
  if (options.kind == DescriptorKind::kGeoDesc) {
    std::string path = options.model_path.empty() ? DefaultModelPath() : options.model_path;
    network_ = std::make_unique<DescriptorNetwork>(LoadModel(path), options.network);
    if (options.dims > 0)
      pca_ = std::make_unique<DescriptorPca>(LoadModelPca(options.pca_path, path, network_->model()));
  } else if (options.kind == DescriptorKind::kTfeat) {
    tfeat_ = std::make_unique<TfeatNetwork>(options.model_path, options.network);
  }
}

FeatureExtractor::~FeatureExtractor() = default;

float DefaultMatchingRatio(const ExtractionOptions& options) {
  if (options.kind != DescriptorKind::kGeoDesc) return DefaultRatio(options.kind);
  const std::string path = options.model_path.empty() ? DefaultModelPath() : options.model_path;
  Check(!path.empty(), "no model file: the shipped models/geodesc.gdm was not found");
  return DefaultRatio(options.kind, ReadModelFile(path).matching_ratio());
}

std::string FeatureExtractor::model_id() const {
  if (network_) return network_->model().id;
  if (tfeat_) return tfeat_->id();
  return {};
}

DescriptionSettings DescriptionOf(const ExtractionOptions& options) {
  DescriptionSettings d;
  d.frames = ResolvedFrameMethod(options);
  if (!IsLearned(options.kind)) return d;
  d.pooling_windows = options.pooling.sizes;
  d.pooling_step = options.pooling.sizes > 1 ? static_cast<float>(options.pooling.step_log2) : 0.0f;
  return d;
}

double FeatureExtractor::window_k() const {
  return network_ ? network_->model().window_k : tfeat_ ? kTfeatWindowK : 0.0;
}

std::vector<float> CropPatches(const cv::Mat& gray, const Keypoints& keypoints, const PatchSamplerOptions& sampler,
                               double* pyramid_seconds, double* crop_seconds) {
  Timer timer;
  ScaleSpace scale_space(gray, SampledBlur(MinScale(keypoints), sampler), SampledBlur(MaxScale(keypoints), sampler));
  if (pyramid_seconds) *pyramid_seconds = timer.Seconds();
  timer.Restart();
  std::vector<float> patches(keypoints.size() * sampler.patch_size * sampler.patch_size);
  SamplePatches(scale_space, keypoints, sampler, patches.data());
  if (crop_seconds) *crop_seconds = timer.Seconds();
  return patches;
}

std::vector<float> CropStandardizedPatches(const cv::Mat& gray, const Keypoints& keypoints, double window_k,
                                           double* pyramid_seconds, double* crop_seconds, bool simd) {
  PatchSamplerOptions sampler;
  sampler.window_k = window_k;
  sampler.standardize = true;
  sampler.simd = simd;
  return CropPatches(gray, keypoints, sampler, pyramid_seconds, crop_seconds);
}

PreparedImage FeatureExtractor::Prepare(const cv::Mat& gray) const {
  Check(!gray.empty() && gray.type() == CV_8UC1, "feature extraction needs an 8-bit grayscale image");
  Timer timer;
  Keypoints keypoints = DetectSiftKeypoints(gray, options_.detector);
  const double detection = timer.Seconds();
  timer.Restart();
  frames_->Estimate(gray, &keypoints);
  const double frames = timer.Seconds();
  PreparedImage p = PrepareKeypoints(gray, keypoints);
  p.timings.detection = detection;
  p.timings.frames = frames;
  if (options_.view_synthesis) AddViews(&p);
  return p;
}

PatchSamplerOptions FeatureExtractor::sampler() const {
  if (options_.kind == DescriptorKind::kTfeat) return TfeatSamplerOptions();
  PatchSamplerOptions sampler;
  sampler.window_k = network_->model().window_k;
  sampler.level_blur = network_->model().level_blur;
  sampler.standardize = true;
  return sampler;
}

std::vector<float> FeatureExtractor::Crop(const cv::Mat& gray, const Keypoints& keypoints, double* pyramid,
                                          double* cropping) const {
  if (options_.pooling.sizes == 1) return CropPatches(gray, keypoints, sampler(), pyramid, cropping);
  return CropPatches(gray, PoolingKeypoints(keypoints, options_.pooling), sampler(), pyramid, cropping);
}

PreparedImage FeatureExtractor::PrepareKeypoints(const cv::Mat& gray, const Keypoints& keypoints) const {
  Check(!gray.empty() && gray.type() == CV_8UC1, "feature extraction needs an 8-bit grayscale image");
  PreparedImage p;
  p.gray = gray;
  p.keypoints = keypoints;
  if (IsLearned(options_.kind) && !keypoints.empty())
    p.patches = Crop(gray, keypoints, &p.timings.pyramid, &p.timings.cropping);
  return p;
}

void FeatureExtractor::AddViews(PreparedImage* p) const {
  Timer timer;
  ViewKeypoints v = SynthesiseViewKeypoints(p->gray, p->keypoints, options_.detector, options_.views);
  p->timings.detection += timer.Seconds();
  // Each keypoint is described in the view that found it (that is the point of
  // the views); they come view by view, so one crop or SIFT call per view.
  const bool network = IsLearned(options_.kind);
  std::vector<cv::Mat> rows;
  for (size_t begin = 0, end; begin < v.in_view.size(); begin = end) {
    for (end = begin; end < v.in_view.size() && v.view_image[end] == v.view_image[begin]; ++end) {}
    Keypoints group(v.in_view.begin() + begin, v.in_view.begin() + end);
    const cv::Mat& image = v.images[v.view_image[begin]];
    Timer frame_timer;
    frames_->Estimate(image, &group);  // in the view that found them
    p->timings.frames += frame_timer.Seconds();
    if (network) {
      double pyramid = 0, cropping = 0;
      const std::vector<float> patches = Crop(image, group, &pyramid, &cropping);
      p->patches.insert(p->patches.end(), patches.begin(), patches.end());
      p->timings.pyramid += pyramid;
      p->timings.cropping += cropping;
    } else if (options_.kind == DescriptorKind::kDspSift) {
      rows.push_back(ComputeDspSiftDescriptors(image, group));
    } else {
      rows.push_back(ComputeSiftDescriptors(image, group, options_.kind == DescriptorKind::kRootSift));
    }
  }
  if (!rows.empty()) cv::vconcat(rows, p->view_descriptors);
  p->view_keypoints = std::move(v.original);
}

FeatureSet FeatureExtractor::Finish(PreparedImage&& p) {
  timings_ = p.timings;
  FeatureSet f;
  f.image_width = p.gray.cols;
  f.image_height = p.gray.rows;
  f.kind = options_.kind;
  f.description = description();
  const size_t count = p.keypoints.size() + p.view_keypoints.size();  // the views' patches follow in p.patches
  cv::Mat descriptors(static_cast<int>(count), 128, CV_32F);
  Timer timer;
  const int sizes = options_.pooling.sizes;
  cv::Mat rows = sizes == 1 ? descriptors : cv::Mat(static_cast<int>(count) * sizes, 128, CV_32F);
  if (IsLearned(options_.kind)) {
    if (network_) {
      f.model_id = network_->model().id;
      f.model_ratio = network_->model().matching_ratio();
      if (count > 0) network_->Describe(p.patches.data(), count * sizes, rows.ptr<float>());
    } else {
      f.model_id = tfeat_->id();
      if (count > 0) tfeat_->Describe(p.patches.data(), count * sizes, rows.ptr<float>());
    }
    if (sizes > 1) descriptors = PoolDescriptorRows(rows.ptr<float>(), count, sizes, 128);
  } else {
    descriptors = options_.kind == DescriptorKind::kDspSift
                      ? ComputeDspSiftDescriptors(p.gray, p.keypoints)
                      : ComputeSiftDescriptors(p.gray, p.keypoints, options_.kind == DescriptorKind::kRootSift);
    if (!p.view_descriptors.empty()) {
      if (descriptors.empty()) descriptors = p.view_descriptors;
      else cv::vconcat(descriptors, p.view_descriptors, descriptors);
    }
  }
  timings_.inference = timer.Seconds();
  f.keypoints = std::move(p.keypoints);
  f.keypoints.insert(f.keypoints.end(), p.view_keypoints.begin(), p.view_keypoints.end());
  if (pca_) descriptors = pca_->Project(descriptors, options_.dims);
  f.descriptors = options_.quantize ? QuantizeDescriptors(descriptors) : descriptors;
  return f;
}

FeatureSet FeatureExtractor::Extract(const cv::Mat& gray) { return Finish(Prepare(gray)); }

FeatureSet FeatureExtractor::Describe(const cv::Mat& gray, const Keypoints& keypoints) {
  return Finish(PrepareKeypoints(gray, keypoints));
}

}  // namespace geodesc
