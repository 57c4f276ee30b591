#include <iomanip>
#include <iostream>

#include "commands.h"
#include "training/trainer.h"
#include "training/training_curves.h"
#include "util/progress.h"

namespace geodesc::cli {

void RegisterTrain(CLI::App& app) {
  struct Args {
    std::vector<std::string> data;
    std::string out, config, init;
    bool resume = false;
    int steps = 0, stop_at = 0, init_warmup = 1000;
    std::string precision;
    std::vector<std::string> set;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("train", "Train the descriptor network on prepared scenes");
  cmd->add_option("--data", args->data, "prepared scene directories (geodesc prepare)")->required();
  cmd->add_option("--out", args->out, "run directory (checkpoints, logs, models)")->required();
  cmd->add_option("--config", args->config, "configuration JSON (configs/*.json); default: GeoDesc, paper settings");
  cmd->add_option("--set", args->set,
                  "KEY=VALUE over the configuration file's keys (repeatable; VALUE as JSON, else a string), "
                  "e.g. --set optimizer=adamw --set jitter_shift=2")
      ->needs(cmd->get_option("--config"));
  cmd->add_flag("--resume", args->resume, "continue from the run directory's checkpoint");
  cmd->add_option("--init", args->init,
                  "a new run starts from this model file's weights and step (fresh optimizer state); "
                  "ignored when --resume finds a checkpoint")
      ->check(CLI::ExistingFile);
  cmd->add_option("--init-warmup", args->init_warmup,
                  "with --init: steps over which the learning rate ramps up linearly (the fresh optimizer "
                  "state would otherwise jolt the trained weights)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--steps", args->steps, "override the configuration's total steps");
  cmd->add_option("--stop-at", args->stop_at, "stop (with a checkpoint) at this step; resume later");
  cmd->add_option("--precision", args->precision,
                  "convolution arithmetic, overriding the configuration: fp32, or bf16 (about 1.8x faster on "
                  "CPUs with AVX512-BF16; `geodesc bench train` measures it). A run may switch on --resume.")
      ->check(CLI::IsMember({"fp32", "bf16"}));
  cmd->callback([args] {
    TrainConfig config = args->config.empty() ? TrainConfig{} : ReadTrainConfig(args->config, args->set);
    if (args->steps > 0) config.steps = args->steps;
    if (!args->precision.empty()) config.precision = ParsePrecision(args->precision);
    TrainOptions options;
    options.data_dirs = args->data;
    options.out_dir = args->out;
    options.resume = args->resume;
    options.init_model = args->init;
    options.init_warmup_steps = args->init_warmup;
    options.stop_at_step = args->stop_at;
    ProgressBar bar("train");
    options.progress = bar.callback();
    options.log = [](const std::string& m) { std::cerr << "\n" << m << std::endl; };
    TrainResult r = Train(config, options);
    bar.Finish();
    std::cout << "trained to step " << r.step << " in " << std::fixed << std::setprecision(1) << r.seconds
              << std::defaultfloat << " s; best validation " << r.best.dump()
              << std::endl;
  });

  // The trainer redraws curves.png at every validation; this redraws it now
  // (a run in progress or killed, another smoothing window).
  struct CurveArgs {
    std::string run, out;
    int window = 100;
  };
  auto curves = std::make_shared<CurveArgs>();
  CLI::App* plot = app.add_subcommand("train-curves", "Draw a training run's curves (PNG) from its log.csv");
  plot->add_option("RUN", curves->run, "run directory (geodesc train --out)")->required();
  plot->add_option("--out", curves->out, "PNG to write (default: RUN/curves.png)");
  plot->add_option("--window", curves->window, "steps per trailing mean of the losses")->capture_default_str();
  plot->callback([curves] {
    const std::string png = curves->out.empty() ? curves->run + "/curves.png" : curves->out;
    DrawTrainingCurves(curves->run + "/log.csv", png, curves->window);
    std::cout << "wrote " << png << std::endl;
  });
}

}  // namespace geodesc::cli
