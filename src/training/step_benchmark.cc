#include "training/step_benchmark.h"

#include <torch/torch.h>

#include <algorithm>
#include <thread>

#include "network/l2net.h"
#include "training/autocast.h"
#include "training/batch_losses.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Learner {
  L2Net net;
  std::unique_ptr<torch::optim::Adam> optimizer;
};

}  // namespace

StepBenchmarkResult BenchmarkTrainSteps(const StepBenchmarkOptions& options) {
  TrainConfig config = options.config;
  config.Check();
  Check(options.repeats >= 1, "bench train: repeats must be >= 1");
  torch::set_num_threads(config.threads > 0 ? config.threads : static_cast<int>(std::thread::hardware_concurrency()));
  const bool geometric = config.batch == BatchKind::kGeometric;
  const int64_t sets = geometric ? config.match_sets : 1;
  const int64_t size = geometric ? config.set_size : config.random_batch;
  torch::manual_seed(options.seed);
  torch::Tensor xa = torch::randn({sets * size, 1, 32, 32});
  torch::Tensor xb = xa + 0.5 * torch::randn_like(xa);  // matching but not identical patches
  std::vector<float> s_patch(sets * size);
  for (size_t i = 0; i < s_patch.size(); ++i) s_patch[i] = static_cast<float>(i % 10) / 10.0f;

  // Two learners from the same initial weights.
  Learner learners[2];
  for (Learner& l : learners) {
    torch::manual_seed(options.seed);
    l.net = L2Net();
    l.net->train();
    l.optimizer = std::make_unique<torch::optim::Adam>(
        l.net->parameters(), torch::optim::AdamOptions(config.lr).weight_decay(config.weight_decay));
  }
  const Precision precisions[2] = {Precision::kFp32, Precision::kBf16};
  StepBenchmarkResult result;
  result.patches_per_step = static_cast<int>(2 * sets * size);
  result.native_bf16 = ResolvePrecision(Precision::kAuto, false) == Precision::kBf16;

  // Same weights, same batch: how different are the bf16 losses and descriptors?
  {
    torch::NoGradGuard no_grad;
    double loss[2];
    for (int p = 0; p < 2; ++p) {
      config.precision = precisions[p];
      loss[p] = ComputeBatchLosses(learners[0].net, config, xa, xb, s_patch, sets, size).loss.item<double>();
    }
    result.loss_relative_difference = std::abs(loss[1] - loss[0]) / std::max(std::abs(loss[0]), 1e-12);
    learners[0].net->eval();
    torch::Tensor f32 = learners[0].net->forward(xa);
    torch::Tensor fb16;
    {
      ScopedAutocast autocast(Precision::kBf16);
      fb16 = learners[0].net->forward(xa);
    }
    torch::Tensor cosine = (f32 * fb16).sum(1);
    result.descriptor_cosine_min = cosine.min().item<double>();
    result.descriptor_cosine_mean = cosine.mean().item<double>();
    learners[0].net->train();
  }

  std::vector<double> seconds[2];
  for (int round = 0; round <= options.repeats; ++round) {
    for (int p = 0; p < 2; ++p) {
      config.precision = precisions[p];
      Timer timer;
      BatchLosses losses = ComputeBatchLosses(learners[p].net, config, xa, xb, s_patch, sets, size);
      learners[p].optimizer->zero_grad();
      losses.loss.backward();
      learners[p].optimizer->step();
      if (round > 0) seconds[p].push_back(timer.Seconds());  // round 0 warms up
    }
  }
  result.fp32_seconds = Median(seconds[0]);
  result.bf16_seconds = Median(seconds[1]);
  return result;
}

}  // namespace geodesc
