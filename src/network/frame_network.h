// The frame networks of Mishkin, Radenovic and Matas (ECCV 2018): AffNet (the
// affine shape of a keypoint's region) and OriNet (its orientation), the
// authors' AffNetFast / OriNetFast on 32x32 patches. Both are six 3x3
// convolutions with BatchNorm without affine parameters and ReLU (channels 16,
// 16, 32 s2, 32, 64 s2, 64), then an 8x8 convolution with bias, tanh and a mean
// over its outputs: 3 numbers (AffNet, padding 0) or 2 (OriNet, padding 1,
// 3x3 outputs averaged). Each patch is standardised inside the network (its
// mean subtracted, divided by its unbiased standard deviation + 1e-7), as the
// authors' input_norm does. Run through FoldedTower: the descriptor's CPU
// dispatch and precision policy.
#pragma once

#include <memory>
#include <string>

#include "features/patch_sampler.h"
#include "network/descriptor_network.h"
#include "network/torch_state_dict.h"

namespace geodesc {

enum class FrameNetworkKind { kAffNet, kOriNet };
const char* FrameNetworkName(FrameNetworkKind kind);  // "AffNet", "OriNet"

class FoldedTower;

class FrameNetwork {
 public:
  // `weights`: the authors' state dict (features.0.weight, features.1.running_mean, ...).
  // Throws Error naming `name` for a missing or misshapen tensor.
  FrameNetwork(FrameNetworkKind kind, const StateDict& weights, const NetworkOptions& options,
               const std::string& name);
  ~FrameNetwork();
  FrameNetwork(FrameNetwork&&) noexcept;
  FrameNetwork& operator=(FrameNetwork&&) noexcept;

  // The network's outputs for `count` raw 32x32 patches (row-major floats,
  // intensities 0..255): count x outputs() floats into `out`.
  void Run(const float* patches, size_t count, float* out) const;

  FrameNetworkKind kind() const { return kind_; }
  int outputs() const { return kind_ == FrameNetworkKind::kAffNet ? 3 : 2; }
  std::string backend_name() const;

 private:
  FrameNetworkKind kind_;
  std::unique_ptr<FoldedTower> tower_;
};

// Reads a published checkpoint (torch.save's legacy format, {epoch, state_dict}).
FrameNetwork LoadFrameNetwork(FrameNetworkKind kind, const std::string& path, const NetworkOptions& options);

// AffNet's three outputs as the authors turn them into a shape: A = [[1 + x0,
// 0], [x1, 1 + x2]], made "up is up" (lower triangular, positive diagonal) with
// determinant 1. The frame it gives multiplies the input frame on the right.
PatchFrame AffNetShape(const float* outputs);

// OriNet's two outputs as an angle, atan2(y0, y1); the frame it gives is the
// input frame times [[cos, sin], [-sin, cos]] (OriNetRotation).
double OriNetAngle(const float* outputs);
PatchFrame OriNetRotation(double angle);

// a * b for 2x2 frames.
PatchFrame Multiply(const PatchFrame& a, const PatchFrame& b);

// fp32 multiply-adds of one forward pass on a 32x32 patch.
double FrameNetworkMultiplyAddsPerPatch(FrameNetworkKind kind);

}  // namespace geodesc
