// Image -> features: SIFT keypoints, then the GeoDesc network (or the TFeat
// baseline) on scale/rotation-normalised patches, or the SIFT/RootSIFT
// baselines, through one interface so that every benchmark compares them on
// the same keypoints.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "features/feature_set.h"
#include "features/patch_sampler.h"
#include "features/sift_detector.h"
#include "network/descriptor_network.h"

namespace geodesc {

struct ExtractionOptions {
  DescriptorKind kind = DescriptorKind::kGeoDesc;
  // GeoDesc: the model file (empty: the shipped model); TFeat: its weights
  // (empty: DefaultTfeatWeightsPath()).
  std::string model_path;
  SiftDetectorOptions detector;
  NetworkOptions network;
  bool quantize = false;   // store uint8 descriptors
  void Check() const;
};

// Per-stage wall times of the last Extract() call, seconds.
struct ExtractionTimings {
  double detection = 0, pyramid = 0, cropping = 0, inference = 0;
};

// An image up to the network: keypoints and their standardised patches (or,
// for SIFT, the image itself), with the times of the stages so far.
struct PreparedImage {
  cv::Mat gray;
  Keypoints keypoints;
  std::vector<float> patches;  // keypoints.size() x 32 x 32, GeoDesc (standardised) and TFeat (raw)
  ExtractionTimings timings;
};

class TfeatNetwork;

class FeatureExtractor {
 public:
  explicit FeatureExtractor(const ExtractionOptions& options);
  ~FeatureExtractor();

  // `gray` is an 8-bit one-channel image.
  FeatureSet Extract(const cv::Mat& gray);
  // Describes given keypoints (e.g. from another detector or a COLMAP model).
  FeatureSet Describe(const cv::Mat& gray, const Keypoints& keypoints);

  // Extract() in two halves, so that the first half of the next image can run
  // while the network describes this one (see ExtractPipelined). Prepare() is
  // const and may run on another thread than Finish().
  PreparedImage Prepare(const cv::Mat& gray) const;
  PreparedImage PrepareKeypoints(const cv::Mat& gray, const Keypoints& keypoints) const;
  FeatureSet Finish(PreparedImage&& prepared);

  const ExtractionOptions& options() const { return options_; }
  const ExtractionTimings& timings() const { return timings_; }
  // Window factor k used for cropping (the model's, or TFeat's), 0 for SIFT.
  double window_k() const;
  const DescriptorNetwork* network() const { return network_.get(); }

 private:
  ExtractionOptions options_;
  std::unique_ptr<DescriptorNetwork> network_;
  std::unique_ptr<TfeatNetwork> tfeat_;
  ExtractionTimings timings_;
};

// Patches for `keypoints` (count x size x size floats), cropped from a scale
// space of `gray` that spans the levels `sampler` reads.
std::vector<float> CropPatches(const cv::Mat& gray, const Keypoints& keypoints, const PatchSamplerOptions& sampler,
                               double* pyramid_seconds = nullptr, double* crop_seconds = nullptr);

// Standardised patches for `keypoints` (count x 32 x 32 floats), cropped from a
// scale space of `gray` with window k. Exposed for benchmarks and tests.
std::vector<float> CropStandardizedPatches(const cv::Mat& gray, const Keypoints& keypoints, double window_k,
                                           double* pyramid_seconds = nullptr, double* crop_seconds = nullptr,
                                           bool simd = true);

}  // namespace geodesc
