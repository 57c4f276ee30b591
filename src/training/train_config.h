// A training run's configuration (configs/*.json), with the paper's defaults
// (§3.4-3.6): geometric batches of 12 match sets x 64, E1 + 0.2 E2, alpha 0.4,
// Adam lr 1e-3, weight decay 1e-4, lr x 0.9 every 10k steps.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "network/descriptor_network.h"
#include "training/augmentation.h"
#include "training/batch_sampler.h"
#include "training/optimizer.h"

namespace geodesc {

enum class BatchKind { kGeometric, kRandom };
enum class LossKind { kGeoDesc, kHardNet };

struct TrainConfig {
  std::string name = "geodesc";
  BatchKind batch = BatchKind::kGeometric;
  LossKind loss = LossKind::kGeoDesc;
  int match_sets = 12;         // N2
  int set_size = 64;           // N1
  int random_batch = 768;      // pairs per random batch
  double alpha = 0.4;          // distance ratio margin of E1
  double lambda = 0.2;         // weight of E2
  bool use_e2 = true;
  double margin = 1.0;         // HardNet margin
  double dropout = 0;          // before the last convolution, as HardNet (0.3); the paper: none
  OptimizerKind optimizer = OptimizerKind::kAdam;  // the paper's; see training/optimizer.h
  double lr = 1e-3, weight_decay = 1e-4, lr_decay = 0.9;
  int lr_decay_every = 10000;
  // >= 0: from this step on the learning rate falls linearly to 0 at `steps`
  // (HardNet's schedule, there from step 0); -1: the step decay alone. A run
  // may set or move it on --resume while it still lies ahead: the steps taken
  // ran under the same rate either way (Train()).
  int lr_linear_from = -1;
  int steps = 20000;
  uint64_t seed = 1;
  bool include_too_similar = false;
  MatchSetSampling set_sampling;  // pair balancing, overlap separation (the paper: neither)
  double window_k = 0;         // 0: take it from the data
  AugmentationOptions augmentation;
  std::vector<std::string> validation_scenes;  // held-out scene names
  int validate_every = 500;
  double checkpoint_every_s = 180;
  // > 0: also keep the checkpoint and the model of every snapshot_every-th step
  // in snapshots/, so that a loss spike can be studied (and resumed) from just
  // before it; the rolling checkpoint.pt keeps only the latest.
  int snapshot_every = 0;
  int threads = 0;
  // Convolution arithmetic of the steps, fp32 or bf16 (training/autocast.h).
  // An execution setting: a run may switch it on --resume, and the run
  // records from which step each precision was used.
  Precision precision = Precision::kFp32;

  void Check() const;
  nlohmann::json ToJson() const;
  static TrainConfig FromJson(const nlohmann::json& j);  // unknown keys are an error
};

// The learning rate of `step` (0-based): lr x lr_decay^(step / lr_decay_every),
// then, from lr_linear_from, that step's rate falling linearly towards 0.
double ScheduledLearningRate(const TrainConfig& config, int step);

// `overrides` are KEY=VALUE strings (`geodesc train --set`), applied over the
// file's keys before the configuration is checked; VALUE is read as JSON
// (0.5, true, ["a", "b"]) and otherwise taken as a string (adamw). The
// controlled training study varies one key of one reference file this way.
TrainConfig ReadTrainConfig(const std::string& path, const std::vector<std::string>& overrides = {});
nlohmann::json ApplyConfigOverrides(nlohmann::json config, const std::vector<std::string>& overrides);

}  // namespace geodesc
