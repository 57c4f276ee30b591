#include "training/step_benchmark.h"

#include <torch/torch.h>

#include <algorithm>
#include <random>
#include <thread>

#include "network/l2net.h"
#include "network/model_file.h"
#include "training/autocast.h"
#include "training/batch_losses.h"
#include "training/batch_sampler.h"
#include "training/optimizer.h"
#include "training/patch_gather.h"
#include "util/cpu_features.h"
#include "util/error.h"
#include "util/timer.h"
#include "util/statistics.h"

namespace geodesc {

namespace {

struct Learner {
  L2Net net;
  std::unique_ptr<torch::optim::Optimizer> optimizer;
};

struct Batch {
  torch::Tensor xa, xb;
  std::vector<float> s_patch;
  int64_t sets = 1, size = 0;
};

Batch SyntheticBatch(const TrainConfig& config, uint64_t seed) {
  Batch b;
  const bool geometric = config.batch == BatchKind::kGeometric;
  b.sets = geometric ? config.match_sets : 1;
  b.size = geometric ? config.set_size : config.random_batch;
  torch::manual_seed(seed);
  b.xa = torch::randn({b.sets * b.size, 1, 32, 32});
  b.xb = b.xa + 0.5 * torch::randn_like(b.xa);  // matching but not identical patches
  b.s_patch.resize(b.sets * b.size);
  for (size_t i = 0; i < b.s_patch.size(); ++i) b.s_patch[i] = static_cast<float>(i % 10) / 10.0f;
  return b;
}

Batch RealBatch(const TrainConfig& config, const std::vector<std::string>& dirs, uint64_t seed,
                std::string* source) {
  std::vector<SceneDataset> scenes;
  for (const std::string& dir : dirs) {
    scenes.push_back(ReadSceneDataset(dir, true));
    *source += (source->empty() ? "" : ", ") + scenes.back().name;
  }
  BatchSampler sampler(&scenes, config.include_too_similar, config.set_sampling);
  std::mt19937_64 rng(seed);
  PairBatch pairs = config.batch == BatchKind::kGeometric ? sampler.Geometric(config.match_sets, config.set_size, rng)
                                                          : sampler.Random(config.random_batch, rng);
  Batch b;
  b.sets = pairs.num_sets;
  b.size = pairs.set_size;
  b.s_patch = pairs.s_patch;
  b.xa = GatherPatches(scenes, pairs.a, nullptr, config.augmentation, nullptr);
  b.xb = GatherPatches(scenes, pairs.b, nullptr, config.augmentation, nullptr);
  return b;
}

torch::Tensor FlatGradient(L2Net& net) {
  std::vector<torch::Tensor> parts;
  for (const torch::Tensor& p : net->parameters()) parts.push_back(p.grad().flatten().clone());
  return torch::cat(parts);
}

}  // namespace

StepBenchmarkResult BenchmarkTrainSteps(const StepBenchmarkOptions& options) {
  TrainConfig config = options.config;
  config.Check();
  Check(options.repeats >= 1, "bench train: repeats must be >= 1");
  torch::set_num_threads(config.threads > 0 ? config.threads : static_cast<int>(std::thread::hardware_concurrency()));
  StepBenchmarkResult result;
  const Batch batch = options.data_dirs.empty() ? SyntheticBatch(config, options.seed)
                                                : RealBatch(config, options.data_dirs, options.seed, &result.batch_source);
  if (options.data_dirs.empty()) result.batch_source = "synthetic";
  result.patches_per_step = static_cast<int>(batch.xa.size(0) + batch.xb.size(0));
  result.native_bf16 = ResolvePrecision(Precision::kAuto, false) == Precision::kBf16;
  result.bf16_skipped = Bf16Unavailable(HostCpu());
  const int measured = result.bf16_skipped.empty() ? 2 : 1;  // fp32 always, bf16 where it runs

  // Two learners from the same initial weights.
  ModelFile model;
  if (!options.model_path.empty()) model = ReadModelFile(options.model_path);
  Learner learners[2];
  for (Learner& l : learners) {
    torch::manual_seed(options.seed);
    l.net = L2Net();
    if (!options.model_path.empty()) LoadL2Net(model, l.net);
    l.net->train();
    l.optimizer = MakeOptimizer(config.optimizer, l.net->parameters(), config.lr, config.weight_decay);
  }
  const Precision precisions[2] = {Precision::kFp32, Precision::kBf16};
  auto losses = [&](Learner& l, Precision p) {
    config.precision = p;
    return ComputeBatchLosses(l.net, config, batch.xa, batch.xb, batch.s_patch, batch.sets, batch.size);
  };

  // Same weights, same batch: losses and gradients of the two precisions.
  torch::Tensor gradient[2];
  for (int p = 0; p < measured; ++p) {
    learners[0].optimizer->zero_grad();
    BatchLosses l = losses(learners[0], precisions[p]);
    l.loss.backward();
    (p == 0 ? result.fp32_loss : result.bf16_loss) = l.loss.item<double>();
    gradient[p] = FlatGradient(learners[0].net);
  }
  learners[0].optimizer->zero_grad();
  if (measured == 2) {
    result.gradient_cosine = torch::cosine_similarity(gradient[0], gradient[1], 0).item<double>();
    result.gradient_norm_ratio = (gradient[1].norm() / gradient[0].norm()).item<double>();
  }
  if (measured == 2) {
    torch::NoGradGuard no_grad;
    learners[0].net->eval();
    torch::Tensor f32 = learners[0].net->forward(batch.xa);
    torch::Tensor fb16;
    {
      ScopedAutocast autocast(Precision::kBf16);
      fb16 = learners[0].net->forward(batch.xa);
    }
    torch::Tensor cosine = (f32 * fb16).sum(1);
    result.descriptor_cosine_min = cosine.min().item<double>();
    result.descriptor_cosine_mean = cosine.mean().item<double>();
    learners[0].net->train();
  }

  std::vector<double> seconds[2];
  for (int round = 0; round <= options.repeats; ++round) {
    for (int p = 0; p < measured; ++p) {
      Timer timer;
      BatchLosses l = losses(learners[p], precisions[p]);
      learners[p].optimizer->zero_grad();
      l.loss.backward();
      learners[p].optimizer->step();
      if (round > 0) seconds[p].push_back(timer.Seconds());  // round 0 warms up
    }
  }
  result.fp32_seconds = Median(seconds[0]);
  result.bf16_seconds = measured == 2 ? Median(seconds[1]) : 0.0;
  return result;
}

}  // namespace geodesc
