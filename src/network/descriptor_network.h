// Inference with a trained tower: BatchNorm folded into the convolutions (the
// statistics are fixed at inference), batched, under torch::InferenceMode, on
// the GPU when LibTorch was built with CUDA and one is present, else on all CPU
// cores. LibTorch stays behind this interface.
#pragma once

#include <memory>
#include <string>

#include "network/model_file.h"

namespace geodesc {

enum class Device { kAuto, kCpu, kCuda };
Device ParseDevice(const std::string& name);  // auto | cpu | cuda

struct NetworkOptions {
  int batch_size = 512;
  int threads = 0;  // 0: all cores
  Device device = Device::kAuto;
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
  std::string device_name() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Loads a model file and validates it as an l2net-v1 tower.
ModelFile LoadModel(const std::string& path);

}  // namespace geodesc
