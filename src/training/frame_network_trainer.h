// Training keypoint-frame networks of our own from SfM geometry: the
// architecture of the published OriNet or AffNet (network/frame_network.h) as a
// trainable module, and a direct geometric loss on pairs of patches of one 3D
// point, whose true relative transform T (a's patch coordinates to b's) the
// prepared scene knows (RelativePatchAffine, dataset/scene_dataset.h). The
// trained weights are written as the authors' state dict in torch.save's legacy
// format, so that FrameOptions::orinet_path / affnet_path take them as they
// take the published files.
//
// Orientation. The frame stage turns a keypoint's frame F into F R(theta),
// R(theta) = [[cos, sin], [-sin, cos]]. The turned patches are related by
// R(theta_b)^-1 T R(theta_a), whose rotation part (polar decomposition T = Q P)
// is R(theta_b)^-1 Q R(theta_a): the identity when R(theta_b) = Q R(theta_a),
// i.e. theta_b = theta_a - phi with phi the angle of Q (counter-clockwise in
// x-right, y-down image terms: atan2(Q10, Q00)). Loss 1 - cos(theta_b -
// theta_a + phi).
//
// Affine shape. The frame stage multiplies the frame by the network's shape A
// (lower triangular, determinant 1; AffNetShape). The shaped patches are
// related by M = A_b^-1 T A_a, which is a similarity exactly when the two
// shapes undo T's skew: then the ellipses A A^T the two frames draw are one
// region of the surface. Loss: (log r)^2 for M's singular-value ratio r, from
// s = |M|_F^2 / det M = r + 1/r (det M = det T: the shapes have determinant
// 1), log r = acosh(s / 2); the log keeps pairs whose planes are off (r large)
// from outweighing the rest. The orientation is left to OriNet or SIFT.
#pragma once

#include <torch/torch.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "network/frame_network.h"
#include "network/torch_state_dict.h"
#include "util/progress.h"

namespace geodesc {

// OriNetFast or AffNetFast: `features` holds the published layout, indices
// 0..19 (conv, BN, ReLU six times, Dropout(0.25), the 8x8 head), so that its
// parameters and buffers carry the published key names (features.0.weight, ...).
class TrainableFrameNetImpl : public torch::nn::Module {
 public:
  explicit TrainableFrameNetImpl(FrameNetworkKind kind = FrameNetworkKind::kOriNet);
  // N x 1 x 32 x 32 raw patches (0..255) -> N x 2 (OriNet: y0, y1; angle
  // atan2(y0, y1)) or N x 3 (AffNet: x0, x1, x2 of AffNetShape).
  torch::Tensor forward(torch::Tensor x);
  FrameNetworkKind kind;
  torch::nn::Sequential features;
};
TORCH_MODULE(TrainableFrameNet);

// The weights and BatchNorm statistics under the published keys (no
// num_batches_tracked: FrameNetwork reads none).
StateDict FrameNetStateDict(TrainableFrameNet& net);
// The inverse, e.g. to start from the published orinet.pth; Error naming
// `name` for a missing or misshapen tensor.
void LoadFrameNet(const StateDict& weights, TrainableFrameNet& net, const std::string& name);
// Legacy torch.save bytes (LoadFrameNetwork reads them), written atomically.
void WriteFrameNet(const std::string& path, TrainableFrameNet& net);

// phi of the header: the angle of T's rotation part; T must have a positive
// determinant.
double RelativeRotationAngle(const Eigen::Matrix2d& t);
// T's anisotropy, the ratio of its singular values (>= 1; 1 for a similarity).
double Anisotropy(const Eigen::Matrix2d& t);

// The frame stage's input for a patch whose wide crop (crop_size^2 uint8,
// covering crop_span x window_k sigma, keypoint at pixel crop_size / 2) is
// given: 32x32 raw floats over +-region sigma of the crop's frame turned by
// R(angle), sampled bilinearly (border replicated).
void FrameInputFromCrop(const uint8_t* crop, int crop_size, double crop_span, double window_k, double region,
                        double angle, float* out);

// Per pair, 1 - cos(theta_b - theta_a + phi) for the networks' outputs ya, yb
// (N x 2) and phi (N), weighted by w (N) and divided by w's sum.
torch::Tensor OrientationLoss(const torch::Tensor& ya, const torch::Tensor& yb, const torch::Tensor& phi,
                              const torch::Tensor& w);
// |theta_b - theta_a + phi| wrapped to [0, pi], per pair (degrees).
std::vector<double> OrientationErrorsDegrees(const torch::Tensor& ya, const torch::Tensor& yb,
                                             const torch::Tensor& phi);

// AffNetShape on N x 3 outputs, differentiable: N x 4 (A row-major).
torch::Tensor AffNetShapeTensor(const torch::Tensor& x);
// M = A_b^-1 T A_a per pair for AffNet outputs xa, xb (N x 3) and T (N x 4, row-major).
torch::Tensor ShapeResidual(const torch::Tensor& xa, const torch::Tensor& xb, const torch::Tensor& t);
// Per pair (log r)^2 (the header), weighted by w and divided by w's sum.
torch::Tensor ShapeLoss(const torch::Tensor& xa, const torch::Tensor& xb, const torch::Tensor& t,
                        const torch::Tensor& w);
// M's singular-value ratio per pair (1: the shapes undo T's skew).
std::vector<double> ShapeAxisRatios(const torch::Tensor& xa, const torch::Tensor& xb, const torch::Tensor& t);

struct FrameTrainOptions {
  FrameNetworkKind kind = FrameNetworkKind::kOriNet;
  std::vector<std::string> scenes;      // prepared scene directories (index version 2 with crops)
  std::vector<std::string> validation;  // held-out scenes for the validation metric
  std::string out_dir;
  int steps = 20000;
  int batch_pairs = 128;
  double lr = 1e-3;            // Adam
  double weight_decay = 1e-4;
  uint64_t seed = 1;
  int validate_every = 1000;   // and at the last step
  int checkpoint_every = 1000; // and at each validation and the last step
  int validation_pairs = 4000; // at most, drawn once
  double region = 5.192;       // +-sigma the network sees (FrameOptions::region)
  // Pairs kept: both patches' plane of surface variation <= this (creases and
  // corners give a plane that is neither side's surface; docs/TRAINING.md).
  double max_surface_variation = 0.05;
  // ... and T's singular-value ratio <= this. Orientation: beyond 2 no rotation
  // aligns the two patches (directions turn by up to asin((r - 1) / (r + 1))
  // from Q's angle, 19.5 degrees at 2), so the target itself is that
  // uncertain. Shape: the skews to learn, up to where a plane's fit is
  // trustworthy. 0: 2 for orientation, 4 for shape (MaxAnisotropy()).
  double max_anisotropy = 0;
  std::string init;            // a state dict to start from (e.g. orinet.pth); empty: random
  int threads = 0;             // 0: all cores
  bool resume = false;
  ProgressCallback progress;   // (step, steps)
  std::function<void(const std::string&)> log;
  void Check() const;
  double MaxAnisotropy() const;
  nlohmann::json ToJson() const;  // what a resumed run must match
};

// The file a trained network is written to: orinet.pth or affnet.pth, the
// names the frame stage looks for in GEODESC_FRAME_WEIGHTS.
const char* FrameWeightsFileName(FrameNetworkKind kind);

struct FrameTrainResult {
  int start_step = 0, steps = 0;
  size_t train_pairs = 0, validation_pairs = 0;
  // The held-out median error: degrees (orientation) or M's axis ratio (shape).
  std::string metric;                 // "median angle error (degrees)", "median residual axis ratio"
  double untrained_reference = 0;     // shape: the median axis ratio of T itself (circles); orientation: 0
  double initial_validation = 0;      // before the first step of this run
  double validation = 0;              // at the last step
  double best_validation = 0;
  std::string weights_path;           // <out>/orinet.pth or affnet.pth (last), <out>/best.pth beside it
};

// Trains and writes <out>/config.json, checkpoint.pt (every checkpoint_every
// steps, atomically), log.csv (step,loss,val_median), the weights, best.pth.
FrameTrainResult TrainFrameNetwork(const FrameTrainOptions& options);

}  // namespace geodesc
