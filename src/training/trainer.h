// Training the tower (paper §3.6): batches from prepared scenes, the
// configured loss, Adam; validation on held-out scenes (FPR95, match-set
// top-1 accuracy) keeping the best model; checkpoints written atomically so
// that --resume continues bit for bit where the last one left off.
//
// A run may start from a trained model file (TrainOptions::init_model); its
// checkpoint and model cards then record where it came from ("init").
//
// Run directory: config.json, checkpoint.pt, log.csv, curves.png, best.gdm,
// last.gdm, and with snapshot_every snapshots/step-NNNNNN.{pt,gdm}.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "training/train_config.h"
#include "util/progress.h"

namespace geodesc {

struct TrainOptions {
  std::vector<std::string> data_dirs;  // prepared scene directories
  std::string out_dir;
  bool resume = false;                 // continue from out_dir/checkpoint.pt if present
  int stop_at_step = 0;                // > 0: stop (with a checkpoint) at this step, before config.steps
  // A new run only (ignored when resuming a checkpoint): start from this model
  // file's weights, at the step its card records, with a fresh Adam state.
  // How a run continues when only the model file survived, not the checkpoint.
  std::string init_model;
  // With init_model: the learning rate ramps up linearly over this many steps.
  // A fresh Adam state makes its first steps about lr in every weight (m/sqrt(v)
  // is +-1 after one gradient): at full lr that undoes the trained model. 1000
  // = 1/(1 - beta2), the horizon of Adam's second-moment average: 100 steps
  // still raised the loss by half (models/HISTORY.md).
  int init_warmup_steps = 1000;
  ProgressCallback progress;
  std::function<void(const std::string&)> log;  // one-line messages
};

struct TrainResult {
  int step = 0;
  double seconds = 0;
  nlohmann::json validation;  // last validation metrics
  nlohmann::json best;        // best validation metrics and their step
};

TrainResult Train(const TrainConfig& config, const TrainOptions& options);

}  // namespace geodesc
