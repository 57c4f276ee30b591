#include <iomanip>
#include <iostream>

#include "commands.h"
#include "training/frame_network_trainer.h"
#include "util/progress.h"

namespace geodesc::cli {

void RegisterTrainFrames(CLI::App& app) {
  auto o = std::make_shared<FrameTrainOptions>();
  auto network = std::make_shared<std::string>("orientation");
  CLI::App* cmd = app.add_subcommand(
      "train-frames", "Train an orientation (OriNet's architecture) or affine-shape network (AffNet's) from prepared "
                      "scenes' geometry; the frame stage takes the weights it writes (orinet.pth, affnet.pth) "
                      "from the folder GEODESC_FRAME_WEIGHTS names");
  cmd->add_option("--network", *network, "orientation or shape")
      ->check(CLI::IsMember({"orientation", "shape"}))->capture_default_str();
  cmd->add_option("--scenes", o->scenes, "prepared training scenes (index version 2, with crops.bin)")->required();
  cmd->add_option("--validation", o->validation, "held-out prepared scenes for the median angle error")->required();
  cmd->add_option("--out", o->out_dir, "run directory (config, checkpoint, log, orinet.pth or affnet.pth, best.pth)")
      ->required();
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
                  "drop pairs whose true transform's singular values differ more than this ratio "
                  "(0: 2 for orientation, 4 for shape)")
      ->capture_default_str();
  cmd->add_option("--init", o->init, "state dict to start from (e.g. the published orinet.pth)");
  cmd->add_option("--threads", o->threads, "CPU threads (0: all cores)")->capture_default_str();
  cmd->add_flag("--resume", o->resume, "continue from the run directory's checkpoint");
  cmd->callback([o, network] {
    ProgressBar bar("train-frames");
    FrameTrainOptions options = *o;
    options.kind = *network == "shape" ? FrameNetworkKind::kAffNet : FrameNetworkKind::kOriNet;
    options.progress = bar.callback();
    options.log = [](const std::string& m) { std::cerr << "\n" << m << std::endl; };
    const FrameTrainResult r = TrainFrameNetwork(options);
    bar.Finish();
    std::cout << "trained steps " << r.start_step << ".." << r.steps << " on " << r.train_pairs << " pairs; "
              << r.metric << " on " << r.validation_pairs << " held-out pairs " << std::fixed << std::setprecision(2)
              << r.initial_validation << " -> " << r.validation << " (best " << r.best_validation;
    if (options.kind == FrameNetworkKind::kAffNet) std::cout << "; circles " << r.untrained_reference;
    std::cout << "); wrote " << r.weights_path << std::endl;
  });
}

}  // namespace geodesc::cli
