// Times training steps (forward, configured loss, backward, Adam) of fp32
// against bf16 autocast on the same synthetic batch, interleaved in one
// process so that a noisy machine affects both alike, and measures how far
// the bf16 step's losses and descriptors are from the fp32 ones.
#pragma once

#include "training/train_config.h"

namespace geodesc {

struct StepBenchmarkOptions {
  TrainConfig config;  // batch shape, loss, optimiser; precision is ignored
  int repeats = 5;     // timed steps per precision (after one warm-up step each)
  uint64_t seed = 1;
};

struct StepBenchmarkResult {
  int patches_per_step = 0;
  double fp32_seconds = 0, bf16_seconds = 0;  // median per step
  double loss_relative_difference = 0;        // |loss_bf16 - loss_fp32| / loss_fp32, first step, same weights
  double descriptor_cosine_min = 0, descriptor_cosine_mean = 0;  // bf16 vs fp32 forward, same weights
  bool native_bf16 = false;                   // the CPU has AVX512-BF16
};

StepBenchmarkResult BenchmarkTrainSteps(const StepBenchmarkOptions& options);

}  // namespace geodesc
