// The frame stage: sets each detected keypoint's frame (orientation, affine
// shape) by the method of FrameOptions (frames/frame_method.h). Positions and
// scales stay the detector's, and no keypoint is dropped, so that every method
// describes the same points.
//
// The networks see the authors' measurement region: a 32x32 patch spanning
// +-mrSize sigma (mrSize 5.192) of the keypoint's current frame, cut from the
// scale-space level of 0.75 patch pixels' blur (as TFeat's patches are). AffNet
// runs once on the upright circle, OriNet on the frame so far (the circle, or
// AffNet's shape), and each multiplies the frame on the right; the descriptor
// then cuts its own window (21.2 sigma for the shipped model) in the final frame.
//   affnet         AffNet's shape with the detector's orientation (the shape's
//                  symmetric factor, rotated to point along it);
//   orinet         upright circle times OriNet's rotation;
//   affnet+orinet  AffNet's up-is-up shape times OriNet's rotation.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "features/affine_shape.h"
#include "features/keypoint.h"
#include "features/patch_sampler.h"
#include "frames/frame_method.h"
#include "network/descriptor_network.h"

namespace geodesc {

// The authors' measurement region (SparseImgRepresenter's mrSize): the
// networks' patch spans +-kFrameRegion sigma.
constexpr double kFrameRegion = 5.192;

enum class FrameNetworkKind;  // network/frame_network.h
class FrameNetwork;

struct FrameOptions {
  FrameMethod method = FrameMethod::kSift;
  // The networks' weights (empty: FrameWeightsPath's default for the method).
  std::string affnet_path, orinet_path;
  double region = kFrameRegion;
  AffineShapeOptions baumberg;  // FrameMethod::kBaumberg
  void Check() const;
};

// The published weights: GEODESC_FRAME_WEIGHTS (a folder), else ../shared/models
// beside the source tree; `file` in it.
std::string DefaultFrameWeightsPath(const std::string& file);
// The project's own (the ours-* methods): GEODESC_OWN_FRAME_WEIGHTS (a folder),
// else models/frames/ of the installed package or the source tree; `file` in it.
std::string DefaultOwnFrameWeightsPath(const std::string& file);
// The weights file `options` runs for `kind` (orinet.pth / affnet.pth): the
// given path, else the method's default folder.
std::string FrameWeightsPath(const FrameOptions& options, FrameNetworkKind kind);
// Where that default comes from, for messages ("../shared/models; set
// GEODESC_FRAME_WEIGHTS to its folder").
std::string FrameWeightsHint(const FrameOptions& options);

// The sampler of the frame networks' patches for `region` (raw values, 32x32).
PatchSamplerOptions FrameNetworkSampler(double region = kFrameRegion);

struct FrameTimings {
  double pyramid = 0, cropping = 0, inference = 0;  // seconds of the last Estimate()
};

class FrameEstimator {
 public:
  FrameEstimator(const FrameOptions& options, const NetworkOptions& network);
  ~FrameEstimator();
  FrameEstimator(FrameEstimator&&) noexcept;
  FrameEstimator& operator=(FrameEstimator&&) noexcept;

  // Sets the frames of `keypoints` found in `gray` (8-bit, one channel). sift
  // and upright change nothing (the detector chose them).
  void Estimate(const cv::Mat& gray, Keypoints* keypoints, FrameTimings* timings = nullptr) const;

  const FrameOptions& options() const { return options_; }
  // "AffNet optimised (frozen TorchScript) fp32, OriNet ...", empty without networks.
  std::string backend_name() const;

 private:
  FrameOptions options_;
  std::unique_ptr<FrameNetwork> affnet_, orinet_;
};

}  // namespace geodesc
