// A convolution tower with its BatchNorm folded in (inference only), run
// batched under torch::InferenceMode the same way for every network of the
// product (the GeoDesc descriptor, the AffNet and OriNet frame networks): on
// the GPU when LibTorch has CUDA and one is present, else on the CPU cores,
// in the precision ResolvePrecision chooses for this machine. LibTorch stays
// behind this interface's users.
//
// Three ways to run the same folded layers (docs/PERFORMANCE.md measures them):
//  - optimised (CPU fp32): a TorchScript graph, frozen and passed through
//    torch::jit::optimize_for_inference (prepacked oneDNN convolutions);
//  - oneDNN tensors (CPU bf16): weights reordered once into oneDNN's blocked
//    layout, activations in oneDNN tensors end to end;
//  - functional: torch::conv2d per layer on plain tensors, on any device and in
//    any precision (the GPU path, and the reference for tests).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "network/descriptor_network.h"

namespace at {
class Tensor;
}

namespace geodesc {

// One convolution of the tower: square kernel, the same stride and padding in
// both directions, BatchNorm already folded into weight and bias.
struct FoldedConv {
  std::vector<int64_t> weight_shape;  // out x in x k x k
  std::vector<float> weight;          // row-major
  std::vector<float> bias;            // out
  int stride = 1;
  int padding = 0;
  bool relu = true;
};

// Folds y = (conv(x) + b - mean) / sqrt(var + eps) into conv'(x) + b'.
void FoldBatchNorm(const std::vector<float>& mean, const std::vector<float>& var, double eps, FoldedConv* conv);

class FoldedTower {
 public:
  FoldedTower(std::vector<FoldedConv> layers, const NetworkOptions& options);
  ~FoldedTower();
  FoldedTower(FoldedTower&&) noexcept;
  FoldedTower& operator=(FoldedTower&&) noexcept;

  // N x 1 x size x size fp32 CPU input; the last layer's output, fp32, on the CPU.
  at::Tensor Forward(const at::Tensor& x) const;

  const NetworkOptions& options() const;  // with the precision resolved
  std::string device_name() const;
  std::string backend_name() const;  // "optimised (frozen TorchScript) fp32", ...
  bool on_gpu() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace geodesc
