// Times training steps (forward, configured loss, backward, Adam) of fp32
// against bf16 autocast on the same batch, interleaved in one process so that
// a noisy machine affects both alike, and measures how far a bf16 step is from
// the fp32 one: loss, descriptors and gradient for the same weights and batch.
// By default random weights and synthetic patches; with a model and prepared
// scenes, the trained weights on a real (unaugmented) batch, the case that
// decides whether bf16 training is faithful.
#pragma once

#include <string>
#include <vector>

#include "training/train_config.h"

namespace geodesc {

struct StepBenchmarkOptions {
  TrainConfig config;                  // batch shape, loss, optimiser; precision is ignored
  int repeats = 5;                     // timed steps per precision (after one warm-up step each)
  uint64_t seed = 1;
  std::string model_path;              // "": random weights
  std::vector<std::string> data_dirs;  // prepared scenes; empty: synthetic patches
};

struct StepBenchmarkResult {
  int patches_per_step = 0;
  double fp32_seconds = 0, bf16_seconds = 0;  // median per step
  // bf16 against fp32, same weights, same batch (before any timed step):
  double fp32_loss = 0, bf16_loss = 0;
  double descriptor_cosine_min = 0, descriptor_cosine_mean = 0;
  double gradient_cosine = 0, gradient_norm_ratio = 0;  // flattened parameter gradients; ratio bf16 / fp32
  bool native_bf16 = false;                             // the CPU has AVX512-BF16
  // Why bf16 was not measured (a CPU that cannot run oneDNN's bf16 kernels);
  // empty when it was. The bf16 fields are then 0.
  std::string bf16_skipped;
  std::string batch_source;                             // "synthetic" or the scenes' names
};

StepBenchmarkResult BenchmarkTrainSteps(const StepBenchmarkOptions& options);

}  // namespace geodesc
