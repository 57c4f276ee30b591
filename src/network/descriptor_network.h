// Inference with a trained tower: BatchNorm folded into the convolutions (the
// statistics are fixed at inference), batched, under torch::InferenceMode, on
// the GPU when LibTorch was built with CUDA and one is present, else on all CPU
// cores. LibTorch stays behind this interface.
//
// Two ways to run the same folded network (docs/PERFORMANCE.md measures them):
//  - optimised (default on the CPU, fp32): the tower as a TorchScript graph,
//    frozen and passed through torch::jit::optimize_for_inference, which turns
//    conv + ReLU into prepacked oneDNN convolutions on blocked tensors;
//  - functional: torch::conv2d per layer on plain tensors, on any device and in
//    any precision (the GPU path, bf16, and the reference for tests).
#pragma once

#include <memory>
#include <string>

#include "network/model_file.h"

namespace geodesc {

enum class Device { kAuto, kCpu, kCuda };
Device ParseDevice(const std::string& name);  // auto | cpu | cuda

// Arithmetic of the convolutions. bf16 keeps the weights and activations in
// bfloat16 (oneDNN AVX512_BF16 kernels on the CPU) and accumulates in fp32;
// descriptors are always returned as fp32 unit vectors. kAuto: bf16 on a CPU
// with AVX512_BF16 (1.6x faster here at the same Oxford matching score, see
// docs/PERFORMANCE.md), fp32 otherwise and on the GPU. An explicit kBf16 on a
// CPU without AVX-512 BW/VL/DQ, where oneDNN has no bf16 kernels, is refused
// when the network is built (util/cpu_features.h: Bf16Unavailable).
enum class Precision { kAuto, kFp32, kBf16 };
Precision ParsePrecision(const std::string& name);  // auto | fp32 | bf16
std::string PrecisionName(Precision precision);
// What kAuto means on `device` of this machine.
Precision ResolvePrecision(Precision precision, bool cuda);

struct NetworkOptions {
  int batch_size = 512;
  int threads = 0;  // 0: all cores
  Device device = Device::kAuto;
  Precision precision = Precision::kAuto;
  // CPU: fp32 as a frozen + optimize_for_inference graph, bf16 on oneDNN tensors
  // with prepacked weights; false: the functional path (the reference).
  bool optimize = true;
  void Check() const;
};

class DescriptorNetwork {
 public:
  DescriptorNetwork(const ModelFile& model, const NetworkOptions& options = {});
  ~DescriptorNetwork();
  DescriptorNetwork(DescriptorNetwork&&) noexcept;
  DescriptorNetwork& operator=(DescriptorNetwork&&) noexcept;

  // Describes `count` standardised 32x32 patches (row-major floats) into
  // `out` (count x 128 floats, unit rows).
  void Describe(const float* patches, size_t count, float* out) const;

  const ModelFile& model() const;
  const NetworkOptions& options() const;
  Precision precision() const;  // the resolved one
  std::string device_name() const;
  // "optimised fp32", "functional bf16", ...: what Describe() runs.
  std::string backend_name() const;
  bool on_gpu() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Loads a model file and validates it as an l2net-v1 tower.
ModelFile LoadModel(const std::string& path);

// fp32 multiply-adds of one forward pass of the tower on a 32x32 patch.
double L2NetMultiplyAddsPerPatch();

// The achievable fp32 rate of this machine's convolution library: a large
// GEMM-shaped (1x1) convolution through the same oneDNN kernels the network
// uses, and a plain matrix product through LibTorch's BLAS, medians of
// `repeats` interleaved calls. GFLOP/s (2 flops per multiply-add). bf16: also
// the bf16 GEMM (0 when false; pass false where Bf16Unavailable(HostCpu())).
struct GemmCeiling {
  double onednn_gflops = 0, blas_gflops = 0, onednn_bf16_gflops = 0;
};
GemmCeiling MeasureGemmCeiling(int repeats, int threads = 0, bool bf16 = true);

// The quantised (int8) backends this LibTorch was built with ("none", "qnnpack", ...).
std::string QuantizedEngines();

}  // namespace geodesc
