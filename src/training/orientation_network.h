// Training an orientation network of our own from SfM geometry: OriNet's
// architecture (network/frame_network.h) as a trainable module, and a direct
// geometric loss on pairs of patches of one 3D point, whose true relative
// transform the prepared scene knows (RelativePatchAffine,
// dataset/scene_dataset.h). The trained weights are written as the authors'
// state dict in torch.save's legacy format, so that FrameOptions::orinet_path
// takes them as it takes the published orinet.pth.
//
// The geometry. The frame stage turns a keypoint's frame F into F R(theta),
// R(theta) = [[cos, sin], [-sin, cos]]. For patches a, b of one point with
// relative transform T (a's patch coordinates to b's), the turned patches are
// related by R(theta_b)^-1 T R(theta_a), whose rotation part (polar
// decomposition T = Q P) is R(theta_b)^-1 Q R(theta_a): the identity when
// R(theta_b) = Q R(theta_a), i.e. theta_b = theta_a - phi with phi the angle
// of Q (counter-clockwise in x-right, y-down image terms: atan2(Q10, Q00)).
#pragma once

#include <torch/torch.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "network/torch_state_dict.h"
#include "util/progress.h"

namespace geodesc {

// OriNetFast: `features` holds the published layout, indices 0..19 (conv, BN,
// ReLU six times, Dropout(0.25), the 8x8 head), so that its parameters and
// buffers carry the published key names (features.0.weight, ...).
class OrientationNetImpl : public torch::nn::Module {
 public:
  OrientationNetImpl();
  // N x 1 x 32 x 32 raw patches (0..255) -> N x 2 (y0, y1); angle atan2(y0, y1).
  torch::Tensor forward(torch::Tensor x);
  torch::nn::Sequential features;
};
TORCH_MODULE(OrientationNet);

// The weights and BatchNorm statistics under the published keys (no
// num_batches_tracked: FrameNetwork reads none).
StateDict OrientationNetStateDict(OrientationNet& net);
// The inverse, e.g. to start from the published orinet.pth; Error naming
// `name` for a missing or misshapen tensor.
void LoadOrientationNet(const StateDict& weights, OrientationNet& net, const std::string& name);
// Legacy torch.save bytes (LoadFrameNetwork reads them), written atomically.
void WriteOrientationNet(const std::string& path, OrientationNet& net);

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

struct OrientationTrainOptions {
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
  // ... and T's singular-value ratio <= this: beyond it no rotation aligns the
  // two patches (directions turn by up to asin((r - 1) / (r + 1)) from Q's
  // angle, 19.5 degrees at 2), so the target itself is that uncertain.
  double max_anisotropy = 2.0;
  std::string init;            // a state dict to start from (e.g. orinet.pth); empty: random
  int threads = 0;             // 0: all cores
  bool resume = false;
  ProgressCallback progress;   // (step, steps)
  std::function<void(const std::string&)> log;
  void Check() const;
  nlohmann::json ToJson() const;  // what a resumed run must match
};

struct OrientationTrainResult {
  int start_step = 0, steps = 0;
  size_t train_pairs = 0, validation_pairs = 0;
  double initial_validation_deg = 0;  // median angle error before the first step of this run
  double validation_deg = 0;          // at the last step
  double best_validation_deg = 0;
  std::string weights_path;           // <out>/orinet.pth (last), <out>/best.pth beside it
};

// Trains and writes <out>/config.json, checkpoint.pt (every checkpoint_every
// steps, atomically), log.csv (step,loss,val_median_deg), orinet.pth, best.pth.
OrientationTrainResult TrainOrientationNetwork(const OrientationTrainOptions& options);

}  // namespace geodesc
