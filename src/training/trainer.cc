#include "training/trainer.h"

#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "dataset/scene_dataset.h"
#include "network/l2net.h"
#include "training/batch_sampler.h"
#include "training/batch_losses.h"
#include "training/checkpoint_file.h"
#include "training/optimizer.h"
#include "training/patch_gather.h"
#include "training/training_curves.h"
#include "training/validation.h"
#include "util/atomic_file.h"
#include "util/cpu_features.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {
namespace fs = std::filesystem;

namespace {


torch::Tensor Describe(L2Net& net, const torch::Tensor& patches) {
  std::vector<torch::Tensor> parts;
  for (int64_t i = 0; i < patches.size(0); i += 1024)
    parts.push_back(net->forward(patches.slice(0, i, std::min(i + 1024, patches.size(0)))));
  return torch::cat(parts);
}

// The held-out figures of the network in its current state (eval mode).
nlohmann::json ValidateNetwork(L2Net& net, const std::vector<SceneDataset>& scenes, const ValidationSet& val) {
  torch::NoGradGuard no_grad;
  net->eval();
  AugmentationOptions none;
  ValidationMetrics metrics = Validate(val, [&](const std::vector<PatchRef>& refs) {
    torch::Tensor f = Describe(net, GatherPatches(scenes, refs, nullptr, none, nullptr)).contiguous();
    return cv::Mat(static_cast<int>(f.size(0)), static_cast<int>(f.size(1)), CV_32F, f.data_ptr<float>()).clone();
  });
  net->train();
  return metrics.ToJson();
}

std::string RngState(const std::mt19937_64& rng) {
  std::ostringstream s;
  s << rng;
  return s.str();
}

void WriteCheckpoint(const std::string& path, L2Net& net, torch::optim::Optimizer& optimizer, int step,
                     const std::mt19937_64& rng, double seconds, const nlohmann::json& best,
                     const nlohmann::json& precision_log, const nlohmann::json& init) {
  WriteCheckpointFile(path, *net, optimizer,
                      {{"step", c10::IValue(static_cast<int64_t>(step))},
                       {"rng", c10::IValue(RngState(rng))},
                       {"seconds", c10::IValue(seconds)},
                       {"best", c10::IValue(best.dump())},
                       {"precision_log", c10::IValue(precision_log.dump())},
                       {"init", c10::IValue(init.dump())}});
}

void ExportModel(const std::string& path, L2Net& net, const TrainConfig& config, double window_k, double level_blur,
                 int step, double seconds, const nlohmann::json& validation, const nlohmann::json& data,
                 const nlohmann::json& precision_log, const nlohmann::json& init) {
  ModelFile model;
  model.window_k = window_k;
  model.level_blur = level_blur;
  model.card = {{"name", config.name}, {"trained", true}, {"steps", step}, {"train_seconds", seconds},
                {"config", config.ToJson()}, {"validation", validation}, {"data", data},
                {"precision_log", precision_log}};
  if (!init.is_null()) model.card["init"] = init;
  StoreL2Net(net, &model);
  WriteModelFile(path, model, true);
}

// The RMS of each convolution's weights: every layer is scale-invariant, so
// their size sets the effective step, and weight decay shrinks them once the
// loss saturates (training/optimizer.h). One row per validation.
constexpr const char* kWeightsHeader = "step,conv0,conv1,conv2,conv3,conv4,conv5,conv6\n";

std::string WeightRmsRow(L2Net& net, int step) {
  std::ostringstream row;
  row << step;
  torch::NoGradGuard no_grad;
  for (const auto& conv : net->convs) row << ',' << conv->weight.detach().pow(2).mean().sqrt().item<double>();
  row << '\n';
  return row.str();
}

// Keeps the log rows up to `step` (a resumed run rewrites what followed).
void TrimLog(const std::string& path, int step) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  std::istringstream in(ReadFileText(path));
  std::string line, kept;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) { kept += line + "\n"; header = false; continue; }
    std::istringstream fields(line);
    int row_step = -1;
    char comma = 0;
    if ((fields >> row_step >> comma) && comma == ',' && row_step <= step &&
        std::count(line.begin(), line.end(), ',') == 7)
      kept += line + "\n";
  }
  WriteFileAtomic(path, kept);
}

}  // namespace

TrainResult Train(const TrainConfig& config, const TrainOptions& options) {
  config.Check();
  auto log = [&](const std::string& m) { if (options.log) options.log(m); };
  Check(!options.data_dirs.empty(), "train: no --data scene directories given");
  Check(!options.out_dir.empty(), "train: no --out directory given");
  if (config.precision == Precision::kBf16) {  // before anything is written
    const std::string unavailable = Bf16Unavailable(HostCpu());
    Check(unavailable.empty(), "train: " + unavailable);
  }
  fs::create_directories(options.out_dir);
  const std::string checkpoint_path = (fs::path(options.out_dir) / "checkpoint.pt").string();
  const std::string config_path = (fs::path(options.out_dir) / "config.json").string();
  const std::string csv_path = (fs::path(options.out_dir) / "log.csv").string();
  std::error_code ec;
  const bool have_checkpoint = fs::exists(checkpoint_path, ec);
  Check(!have_checkpoint || options.resume,
        options.out_dir + ": holds a checkpoint already; pass --resume to continue it or choose another --out");
  Precision stored_precision = config.precision;
  torch::serialize::InputArchive archive;
  int checkpoint_step = 0;
  if (have_checkpoint) {
    try {
      archive.load_from(checkpoint_path);
      c10::IValue v;
      archive.read("step", v);
      checkpoint_step = static_cast<int>(v.toInt());
    } catch (const c10::Error& e) {
      throw Error(checkpoint_path + ": unreadable checkpoint (" + e.what_without_backtrace() + ")");
    }
    nlohmann::json stored = nlohmann::json::parse(ReadFileText(config_path), nullptr, false);
    Check(!stored.is_discarded() && stored.is_object(), config_path + ": not a JSON object");
    TrainConfig before = TrainConfig::FromJson(stored);  // defaults for keys added since the run began
    stored_precision = before.precision;
    before.precision = config.precision;  // an execution setting, free to change (recorded below)
    // The linear decay may be set or moved while both starts lie ahead: every
    // step taken had the same rate, so the run equals one begun with the new value.
    const auto ahead = [&](int from) { return from < 0 || from >= checkpoint_step; };
    const bool schedule_moved = before.lr_linear_from != config.lr_linear_from;
    if (schedule_moved) {
      Check(ahead(before.lr_linear_from) && ahead(config.lr_linear_from),
            config_path + ": lr_linear_from cannot change to " + std::to_string(config.lr_linear_from) +
                " at step " + std::to_string(checkpoint_step) + " (the steps taken would have had another rate)");
      before.lr_linear_from = config.lr_linear_from;
    }
    Check(before.ToJson() == config.ToJson(), config_path + ": the run was started with a different configuration");
    if (stored_precision != config.precision || schedule_moved)
      WriteFileAtomic(config_path, config.ToJson().dump(2) + "\n");
    if (schedule_moved)
      log("lr_linear_from " + std::to_string(config.lr_linear_from) + " from step " + std::to_string(checkpoint_step));
  } else {
    WriteFileAtomic(config_path, config.ToJson().dump(2) + "\n");
  }
  torch::set_num_threads(config.threads > 0 ? config.threads : static_cast<int>(std::thread::hardware_concurrency()));

  // Scenes, split into training and validation by name.
  std::vector<SceneDataset> train_scenes, val_scenes;
  nlohmann::json data = nlohmann::json::array();
  double window_k = config.window_k, level_blur = 0;
  for (const std::string& dir : options.data_dirs) {
    SceneDataset scene = ReadSceneDataset(dir, true);
    if (window_k == 0) window_k = scene.window_k;
    Check(std::abs(scene.window_k - window_k) < 1e-6,
          dir + ": prepared with window k = " + std::to_string(scene.window_k) + ", the run uses " +
              std::to_string(window_k) + " (training and extraction windows must agree)");
    if (level_blur == 0) level_blur = scene.level_blur;
    Check(std::abs(scene.level_blur - level_blur) < 1e-9,
          dir + ": patches sampled at level blur " + std::to_string(scene.level_blur) + ", the other scenes at " +
              std::to_string(level_blur) + " (one run, one blur: extraction samples the model's)");
    bool is_val = std::find(config.validation_scenes.begin(), config.validation_scenes.end(), scene.name) !=
                  config.validation_scenes.end();
    data.push_back({{"scene", scene.name}, {"patches", scene.records.size()}, {"pairs", scene.pairs.size()},
                    {"role", is_val ? "validation" : "training"}});
    (is_val ? val_scenes : train_scenes).push_back(std::move(scene));
  }
  Check(!train_scenes.empty(), "train: every scene is a validation scene; nothing to train on");
  BatchSampler sampler(&train_scenes, config.include_too_similar, config.set_sampling);
  log("training on " + std::to_string(train_scenes.size()) + " scenes (" + std::to_string(sampler.num_eligible_pairs()) +
      " image pairs, " + std::to_string(sampler.num_tracks()) + " tracks), validating on " +
      std::to_string(val_scenes.size()));

  ValidationSet val;
  if (!val_scenes.empty()) val = MakeValidationSet(&val_scenes, config.set_size, config.seed);

  torch::manual_seed(config.seed);
  L2Net net;
  net->dropout_rate = config.dropout;
  std::unique_ptr<torch::optim::Optimizer> optimizer_owner =
      MakeOptimizer(config.optimizer, net->parameters(), config.lr, config.weight_decay);
  torch::optim::Optimizer& optimizer = *optimizer_owner;
  std::mt19937_64 rng(config.seed);
  int step = 0;
  double seconds_before = 0;
  nlohmann::json best = {{"matchset_accuracy", -1.0}};
  // From which step each precision was used: [{"from_step", "precision"}, ...].
  nlohmann::json precision_log = nlohmann::json::array();
  nlohmann::json init;  // null, or the model file the run started from
  if (have_checkpoint) {
    torch::serialize::InputArchive model_archive, optim_archive;
    archive.read("model", model_archive);
    archive.read("optimizer", optim_archive);
    net->load(model_archive);
    optimizer.load(optim_archive);
    c10::IValue v;
    step = checkpoint_step;
    archive.read("rng", v); { std::istringstream s(v.toStringRef()); s >> rng; }
    archive.read("seconds", v); seconds_before = v.toDouble();
    archive.read("best", v); best = nlohmann::json::parse(v.toStringRef());
    if (archive.try_read("precision_log", v)) precision_log = nlohmann::json::parse(v.toStringRef());
    else precision_log.push_back({{"from_step", 0}, {"precision", PrecisionName(stored_precision)}});
    if (archive.try_read("init", v)) init = nlohmann::json::parse(v.toStringRef());
    log("resumed at step " + std::to_string(step));
    if (!options.init_model.empty()) log("--init ignored: the run continues from its own checkpoint");
  } else if (!options.init_model.empty()) {
    ModelFile start = ReadModelFile(options.init_model);
    Check(std::abs(start.window_k - window_k) < 1e-6,
          options.init_model + ": trained with window k = " + std::to_string(start.window_k) + ", the data has " +
              std::to_string(window_k));
    Check(std::abs(start.level_blur - level_blur) < 1e-9,
          options.init_model + ": trained on patches at level blur " + std::to_string(start.level_blur) +
              ", the data has " + std::to_string(level_blur));
    LoadL2Net(start, net);
    const nlohmann::json& card = start.card;
    step = start.steps();
    Check(step >= 0 && step < config.steps, options.init_model + ": its card says step " + std::to_string(step) +
                                                ", not below the configuration's " + std::to_string(config.steps));
    seconds_before = card.value("train_seconds", 0.0);
    if (card.contains("precision_log") && card["precision_log"].is_array()) precision_log = card["precision_log"];
    else if (step > 0) precision_log.push_back({{"from_step", 0}, {"precision", "fp32"}});
    // Batches must not replay the ones the run began with from step 0.
    std::seed_seq seq{static_cast<uint64_t>(config.seed), static_cast<uint64_t>(step)};
    rng.seed(seq);
    Check(options.init_warmup_steps >= 0, "train: negative --init-warmup");
    init = {{"model", fs::path(options.init_model).filename().string()}, {"id", start.id}, {"step", step},
            {"optimizer", "fresh optimizer state from this step"}, {"lr_warmup_steps", options.init_warmup_steps}};
    log("starting at step " + std::to_string(step) + " from " + options.init_model + " (id " + start.id +
        "), with a fresh optimizer state and the lr ramped up over " + std::to_string(options.init_warmup_steps) +
        " steps");
  }
  // A resumed run rewrites the rows after its checkpoint; a new one drops the
  // rows of a run killed before its first checkpoint.
  TrimLog(csv_path, have_checkpoint ? step : 0);
  const std::string weights_path = (fs::path(options.out_dir) / "weights.csv").string();
  TrimLog(weights_path, have_checkpoint ? step : 0);
  if (precision_log.empty() || precision_log.back()["precision"] != PrecisionName(config.precision)) {
    if (!precision_log.empty())
      log("precision " + precision_log.back()["precision"].get<std::string>() + " -> " + PrecisionName(config.precision) +
          " from step " + std::to_string(step));
    precision_log.push_back({{"from_step", step}, {"precision", PrecisionName(config.precision)}});
  }
  if (config.precision == Precision::kBf16 && ResolvePrecision(Precision::kAuto, false) != Precision::kBf16)
    log("warning: this CPU has no AVX512-BF16; bf16 is emulated and may be slower than fp32 (geodesc bench train)");
  if (!fs::exists(csv_path, ec)) WriteFileAtomic(csv_path, "step,loss,e1,e2,lr,patches_per_s,val_fpr95,val_accuracy\n");
  std::ofstream csv(csv_path, std::ios::app);
  if (!fs::exists(weights_path, ec)) WriteFileAtomic(weights_path, kWeightsHeader);
  std::ofstream weights_csv(weights_path, std::ios::app);

  const int last_step = options.stop_at_step > 0 ? std::min(options.stop_at_step, config.steps) : config.steps;
  Timer run_timer, checkpoint_timer;
  TrainResult result;
  nlohmann::json validation;
  net->train();
  const int init_step = init.is_null() ? 0 : init["step"].get<int>();
  const int warmup = init.is_null() ? 0 : init.value("lr_warmup_steps", 0);
  while (step < last_step) {
    Timer step_timer;
    double lr = ScheduledLearningRate(config, step);
    // Ramp up after a start from a model file (TrainOptions::init_warmup_steps).
    if (step - init_step < warmup) lr *= static_cast<double>(step - init_step + 1) / (warmup + 1);
    SetLearningRate(optimizer, lr);
    PairBatch batch = config.batch == BatchKind::kGeometric
                          ? sampler.Geometric(config.match_sets, config.set_size, rng)
                          : sampler.Random(config.random_batch, rng);
    std::vector<int> transforms(batch.size());
    for (int& t : transforms) t = RandomPairTransform(config.augmentation, rng);
    torch::Tensor xa = GatherPatches(train_scenes, batch.a, &transforms, config.augmentation, &rng);
    torch::Tensor xb = GatherPatches(train_scenes, batch.b, &transforms, config.augmentation, &rng);
    const int64_t b = xa.size(0);
    BatchLosses losses = ComputeBatchLosses(net, config, xa, xb, batch.s_patch, batch.num_sets, batch.set_size);
    torch::Tensor loss = losses.loss, e1 = losses.e1, e2 = losses.e2;
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
    ++step;
    const double patches_per_s = 2.0 * b / step_timer.Seconds();

    std::string val_fpr, val_acc;
    bool validated = false, improved = false;
    if (!val_scenes.empty() && (step % config.validate_every == 0 || step == last_step)) {
      validation = ValidateNetwork(net, val_scenes, val);
      validation["step"] = step;
      val_fpr = std::to_string(validation["fpr95"].get<double>());
      val_acc = std::to_string(validation["matchset_accuracy"].get<double>());
      validated = true;
      improved = validation["matchset_accuracy"].get<double>() > best["matchset_accuracy"].get<double>();
      if (improved) best = validation;
    }
    // One time for every file this step writes: the same weights then make the
    // same model file (and id) whether written as best, snapshot or last.
    const double seconds = seconds_before + run_timer.Seconds();
    if (improved)
      ExportModel((fs::path(options.out_dir) / "best.gdm").string(), net, config, window_k, level_blur, step, seconds,
                  validation, data, precision_log, init);
    csv << step << ',' << loss.item<double>() << ',' << e1.item<double>() << ',' << e2.item<double>() << ',' << lr
        << ',' << patches_per_s << ',' << val_fpr << ',' << val_acc << '\n';
    if (validated) {
      weights_csv << WeightRmsRow(net, step);
      weights_csv.flush();
      csv.flush();
      DrawTrainingCurves(csv_path, (fs::path(options.out_dir) / "curves.png").string());
      log("step " + std::to_string(step) + ": val FPR95 " + val_fpr + ", match-set top-1 " + val_acc);
    }
    if (config.snapshot_every > 0 && step % config.snapshot_every == 0) {
      char name[32];
      std::snprintf(name, sizeof(name), "step-%06d", step);
      const fs::path dir = fs::path(options.out_dir) / "snapshots";
      fs::create_directories(dir);
      const std::string stem = (dir / name).string();
      ExportModel(stem + ".gdm", net, config, window_k, level_blur, step, seconds, validation, data, precision_log,
                  init);
      WriteCheckpoint(stem + ".pt", net, optimizer, step, rng, seconds, best, precision_log, init);
    }
    if (checkpoint_timer.Seconds() >= config.checkpoint_every_s || step == last_step) {
      csv.flush();
      // The checkpoint is the commit point, so it goes last: killed between the
      // two writes, a resume redoes these steps and rewrites last.gdm. The other
      // order could leave a final checkpoint with a stale last.gdm (the kill tests
      // found one), and resuming at the last step writes nothing.
      ExportModel((fs::path(options.out_dir) / "last.gdm").string(), net, config, window_k, level_blur, step, seconds,
                  validation, data, precision_log, init);
      WriteCheckpoint(checkpoint_path, net, optimizer, step, rng, seconds, best, precision_log, init);
      checkpoint_timer.Restart();
    }
    if (options.progress) options.progress(static_cast<size_t>(step), static_cast<size_t>(last_step));
  }
  csv.flush();
  if (fs::exists(csv_path, ec)) DrawTrainingCurves(csv_path, (fs::path(options.out_dir) / "curves.png").string());
  result.step = step;
  result.seconds = seconds_before + run_timer.Seconds();
  result.validation = validation;
  result.best = best;
  return result;
}

}  // namespace geodesc
