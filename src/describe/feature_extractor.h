// Image -> features: SIFT keypoints, then the GeoDesc network (or the TFeat
// baseline) on scale/rotation-normalised patches, or the SIFT/RootSIFT/DSP-SIFT
// baselines, through one interface so that every benchmark compares them on
// the same keypoints.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "describe/domain_pooling.h"
#include "describe/view_synthesis_options.h"
#include "features/feature_set.h"
#include "features/patch_sampler.h"
#include "features/sift_detector.h"
#include "frames/frame_estimator.h"
#include "image/image_io.h"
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
  // Compact descriptors (features/descriptor_pca.h; GeoDesc only): > 0 projects
  // onto the first `dims` principal directions of the model's PCA (`pca_path`,
  // empty: DefaultPcaPath of the model), renormalised, before any
  // quantisation; 0: the full 128 dimensions.
  int dims = 0;
  std::string pca_path;
  // Affine view synthesis (describe/view_synthesis.h): the image's features
  // plus those its synthetic views add, mapped back into it and de-duplicated,
  // so that one feature set per image (a feature file, a database's rows)
  // serves extreme viewpoints. Off by default: 17 more views cost time.
  bool view_synthesis = false;
  ViewSynthesisOptions views;
  // The frame stage (frames/frame_estimator.h; other than sift and upright,
  // GeoDesc and TFeat only): how each keypoint's patch frame is chosen. upright
  // and the OriNet methods detect upright keypoints (SIFT's several
  // orientations at one point would become one frame). detector.upright with
  // frames sift means upright. kDefault (the default): DefaultFrameMethod(kind).
  FrameOptions frames{FrameMethod::kDefault};
  // Domain-size pooling (describe/domain_pooling.h; GeoDesc and TFeat): each
  // descriptor the renormalised mean over pooling.sizes windows. Off (1) by
  // default: it costs that many times the network's work.
  DomainPoolingOptions pooling;
  // The pipelines that read image files (colmap_export, feature_directory)
  // refuse images above this many pixels before decoding them (image/image_io.h).
  int64_t max_image_pixels = kDefaultMaxImagePixels;
  void Check() const;
};

// The frames `kind` gets by default, chosen on the validation scenes' real
// pairs by correct matches at SIFT's precision (scripts/frames_validation.sh,
// docs/FRAMES.md): ours-affnet for the GeoDesc model; sift for TFeat (not
// measured with other frames) and for the SIFT descriptors (they take only their own).
FrameMethod DefaultFrameMethod(DescriptorKind kind);
// options.frames.method with kDefault resolved for options.kind, and
// detector.upright (with sift or the default) as upright.
FrameMethod ResolvedFrameMethod(const ExtractionOptions& options);

// The description settings of the features extracted with `options`
// (FeatureSet::description): the defaults for the SIFT kinds, apart from upright frames.
DescriptionSettings DescriptionOf(const ExtractionOptions& options);

// Per-stage wall times of the last Extract() call, seconds.
struct ExtractionTimings {
  double detection = 0, frames = 0, pyramid = 0, cropping = 0, inference = 0;
};

// An image up to the network: keypoints and their standardised patches (or,
// for SIFT, the image itself), with the times of the stages so far.
struct PreparedImage {
  cv::Mat gray;
  Keypoints keypoints;
  // keypoints.size() x 32 x 32, GeoDesc (standardised) and TFeat (raw); with
  // domain pooling, pooling.sizes patches a keypoint (PoolingKeypoints' order).
  std::vector<float> patches;
  // With view synthesis: the keypoints the views add (original coordinates),
  // which follow `keypoints` in the features. Their patches, cut in their
  // views, follow the others in `patches`; for the SIFT kinds their
  // descriptors, computed in the views, are `view_descriptors`.
  Keypoints view_keypoints;
  cv::Mat view_descriptors;
  ExtractionTimings timings;
};

class TfeatNetwork;
struct DescriptorPca;

// The PCA for `dims` > 0 of `model` (ExtractionOptions::pca_path semantics):
// read from `pca_path` (empty: DefaultPcaPath(model_path)) and checked to be
// fitted on this model's descriptors; throws Error naming the file.
DescriptorPca LoadModelPca(const std::string& pca_path, const std::string& model_path, const ModelFile& model);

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
  const FrameEstimator& frames() const { return *frames_; }
  // The model id its feature sets carry (FeatureSet::model_id): empty for SIFT.
  std::string model_id() const;
  // The description settings its feature sets carry (DescriptionOf(options())).
  DescriptionSettings description() const { return DescriptionOf(options_); }

 private:
  PatchSamplerOptions sampler() const;  // GeoDesc's or TFeat's patches
  // CropPatches with this extractor's sampler, one patch per pooled window.
  std::vector<float> Crop(const cv::Mat& gray, const Keypoints& keypoints, double* pyramid, double* cropping) const;
  // Adds the synthetic views' keypoints, and their patches or descriptors, to `p`.
  void AddViews(PreparedImage* p) const;

  ExtractionOptions options_;
  std::unique_ptr<DescriptorNetwork> network_;
  std::unique_ptr<TfeatNetwork> tfeat_;
  std::unique_ptr<DescriptorPca> pca_;
  std::unique_ptr<FrameEstimator> frames_;
  ExtractionTimings timings_;
};

// The ratio matching uses by default for features extracted with `options`:
// the GeoDesc model's calibrated ratio (read from its file's card), else
// DefaultRatio(kind) (0.89 GeoDesc, 0.8 the others).
float DefaultMatchingRatio(const ExtractionOptions& options);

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
