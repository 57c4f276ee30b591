#include <iomanip>
#include <iostream>

#include "commands.h"
#include "training/orientation_network.h"
#include "util/progress.h"

namespace geodesc::cli {

void RegisterTrainFrames(CLI::App& app) {
  auto o = std::make_shared<OrientationTrainOptions>();
  CLI::App* cmd = app.add_subcommand(
      "train-frames", "Train an orientation network (OriNet's architecture) from prepared scenes' geometry; "
                      "the weights it writes are taken by --frames orinet through GEODESC_FRAME_WEIGHTS");
  cmd->add_option("--scenes", o->scenes, "prepared training scenes (index version 2, with crops.bin)")->required();
  cmd->add_option("--validation", o->validation, "held-out prepared scenes for the median angle error")->required();
  cmd->add_option("--out", o->out_dir, "run directory (config, checkpoint, log, orinet.pth, best.pth)")->required();
  cmd->add_option("--steps", o->steps, "total training steps")->capture_default_str();
  cmd->add_option("--batch", o->batch_pairs, "patch pairs per step")->capture_default_str();
  cmd->add_option("--lr", o->lr, "Adam learning rate")->capture_default_str();
  cmd->add_option("--weight-decay", o->weight_decay, "Adam weight decay")->capture_default_str();
  cmd->add_option("--seed", o->seed, "random seed")->capture_default_str();
  cmd->add_option("--validate-every", o->validate_every, "steps between validations")->capture_default_str();
  cmd->add_option("--checkpoint-every", o->checkpoint_every, "steps between checkpoints")->capture_default_str();
  cmd->add_option("--validation-pairs", o->validation_pairs, "validation pairs (at most)")->capture_default_str();
  cmd->add_option("--max-surface-variation", o->max_surface_variation,
                  "drop pairs with a patch whose plane is less flat than this")->capture_default_str();
  cmd->add_option("--max-anisotropy", o->max_anisotropy,
                  "drop pairs whose true transform's singular values differ more than this ratio")
      ->capture_default_str();
  cmd->add_option("--init", o->init, "state dict to start from (e.g. the published orinet.pth)");
  cmd->add_option("--threads", o->threads, "CPU threads (0: all cores)")->capture_default_str();
  cmd->add_flag("--resume", o->resume, "continue from the run directory's checkpoint");
  cmd->callback([o] {
    ProgressBar bar("train-frames");
    OrientationTrainOptions options = *o;
    options.progress = bar.callback();
    options.log = [](const std::string& m) { std::cerr << "\n" << m << std::endl; };
    const OrientationTrainResult r = TrainOrientationNetwork(options);
    bar.Finish();
    std::cout << "trained steps " << r.start_step << ".." << r.steps << " on " << r.train_pairs
              << " pairs; median angle error on " << r.validation_pairs << " held-out pairs " << std::fixed
              << std::setprecision(1) << r.initial_validation_deg << " -> " << r.validation_deg << " degrees (best "
              << r.best_validation_deg << "); wrote " << r.weights_path << std::endl;
  });
}

}  // namespace geodesc::cli
