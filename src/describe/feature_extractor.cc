#include "describe/feature_extractor.h"

#include "describe/quantize.h"
#include "describe/sift_descriptor.h"
#include "image/scale_space.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {

void ExtractionOptions::Check() const {
  detector.Check();
  network.Check();
}

FeatureExtractor::FeatureExtractor(const ExtractionOptions& options) : options_(options) {
  options.Check();
  if (options.kind == DescriptorKind::kGeoDesc) {
    std::string path = options.model_path.empty() ? DefaultModelPath() : options.model_path;
    network_ = std::make_unique<DescriptorNetwork>(LoadModel(path), options.network);
  }
}

FeatureExtractor::~FeatureExtractor() = default;

double FeatureExtractor::window_k() const { return network_ ? network_->model().window_k : 0.0; }

std::vector<float> CropStandardizedPatches(const cv::Mat& gray, const Keypoints& keypoints, double window_k,
                                           double* pyramid_seconds, double* crop_seconds) {
  Timer timer;
  ScaleSpace scale_space(gray, MaxScale(keypoints));
  if (pyramid_seconds) *pyramid_seconds = timer.Seconds();
  timer.Restart();
  PatchSamplerOptions sampler;
  sampler.window_k = window_k;
  sampler.standardize = true;
  std::vector<float> patches(keypoints.size() * 32 * 32);
  SamplePatches(scale_space, keypoints, sampler, patches.data());
  if (crop_seconds) *crop_seconds = timer.Seconds();
  return patches;
}

FeatureSet FeatureExtractor::Extract(const cv::Mat& gray) {
  Check(!gray.empty() && gray.type() == CV_8UC1, "feature extraction needs an 8-bit grayscale image");
  Timer timer;
  Keypoints keypoints = DetectSiftKeypoints(gray, options_.detector);
  double detection = timer.Seconds();
  FeatureSet features = Describe(gray, keypoints);
  timings_.detection = detection;
  return features;
}

FeatureSet FeatureExtractor::Describe(const cv::Mat& gray, const Keypoints& keypoints) {
  Check(!gray.empty() && gray.type() == CV_8UC1, "feature extraction needs an 8-bit grayscale image");
  timings_ = {};
  FeatureSet f;
  f.image_width = gray.cols;
  f.image_height = gray.rows;
  f.keypoints = keypoints;
  f.kind = options_.kind;
  cv::Mat descriptors(static_cast<int>(keypoints.size()), 128, CV_32F);
  if (options_.kind == DescriptorKind::kGeoDesc) {
    f.model_id = network_->model().id;
    if (!keypoints.empty()) {
      std::vector<float> patches = CropStandardizedPatches(gray, keypoints, network_->model().window_k,
                                                           &timings_.pyramid, &timings_.cropping);
      Timer timer;
      network_->Describe(patches.data(), keypoints.size(), descriptors.ptr<float>());
      timings_.inference = timer.Seconds();
    }
  } else {
    Timer timer;
    descriptors = ComputeSiftDescriptors(gray, keypoints, options_.kind == DescriptorKind::kRootSift);
    timings_.inference = timer.Seconds();
  }
  f.descriptors = options_.quantize ? QuantizeDescriptors(descriptors) : descriptors;
  return f;
}

}  // namespace geodesc
