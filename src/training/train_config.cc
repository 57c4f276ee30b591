#include "training/train_config.h"

#include <cmath>
#include <set>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/json_number.h"

namespace geodesc {

void TrainConfig::Check() const {
  geodesc::Check(match_sets >= 1 && set_size >= 2 && random_batch >= 2, "config: batch sizes too small");
  geodesc::Check(alpha > 0 && alpha < 1, "config: alpha must be in (0, 1)");
  geodesc::Check(lambda >= 0 && margin > 0, "config: lambda >= 0 and margin > 0 required");
  geodesc::Check(dropout >= 0 && dropout < 1, "config: dropout must be in [0, 1)");
  geodesc::Check(lr > 0 && weight_decay >= 0 && lr_decay > 0 && lr_decay <= 1 && lr_decay_every > 0,
                 "config: invalid learning-rate schedule");
  geodesc::Check(lr_linear_from >= -1 && lr_linear_from < steps,
                 "config: lr_linear_from must be -1 (off) or a step in [0, steps)");
  geodesc::Check(steps >= 1, "config: steps must be >= 1");
  geodesc::Check(validate_every >= 1 && checkpoint_every_s > 0, "config: invalid validation/checkpoint interval");
  geodesc::Check(snapshot_every >= 0, "config: snapshot_every must be >= 0 (0: no snapshots)");
  geodesc::Check(window_k >= 0, "config: window_k must be >= 0");
  geodesc::Check(precision != Precision::kAuto, "config: precision must be fp32 or bf16");
  set_sampling.Check();
  augmentation.Check();
}

nlohmann::json TrainConfig::ToJson() const {
  return {{"name", name},
          {"batch", batch == BatchKind::kGeometric ? "geometric" : "random"},
          {"loss", loss == LossKind::kGeoDesc ? "geodesc" : "hardnet"},
          {"match_sets", match_sets}, {"set_size", set_size}, {"random_batch", random_batch},
          {"alpha", alpha}, {"lambda", lambda}, {"use_e2", use_e2}, {"margin", margin}, {"dropout", dropout},
          {"optimizer", OptimizerKindName(optimizer)}, {"lr", lr}, {"weight_decay", weight_decay},
          {"lr_decay", lr_decay}, {"lr_decay_every", lr_decay_every},
          {"lr_linear_from", lr_linear_from},
          {"steps", steps}, {"seed", seed}, {"include_too_similar", include_too_similar},
          {"balanced_pairs", set_sampling.balanced}, {"set_min_separation", set_sampling.min_separation},
          {"window_k", window_k},
          {"augment_flip", augmentation.flip}, {"augment_rotate90", augmentation.rotate90},
          {"augment_photometric", augmentation.photometric}, {"augment_brightness", augmentation.brightness},
          {"augment_contrast", augmentation.contrast}, {"augment_gamma", augmentation.gamma},
          {"augment_noise", augmentation.noise}, {"jitter_shift", augmentation.jitter_shift},
          {"jitter_scale", augmentation.jitter_scale}, {"jitter_rotation", augmentation.jitter_rotation},
          {"jitter_anisotropy", augmentation.jitter_anisotropy},
          {"validation_scenes", validation_scenes}, {"validate_every", validate_every},
          {"checkpoint_every_s", checkpoint_every_s}, {"snapshot_every", snapshot_every}, {"threads", threads},
          {"precision", PrecisionName(precision)}};
}

namespace {

template <typename T>
T Integer(const nlohmann::json& j, const std::string& key, T fallback) {
  return j.contains(key) ? JsonInteger<T>(j.at(key), "config: '" + key + "'") : fallback;
}

double Number(const nlohmann::json& j, const std::string& key, double fallback) {
  if (!j.contains(key)) return fallback;
  const nlohmann::json& v = j.at(key);
  geodesc::Check(v.is_number() && std::isfinite(v.get<double>()), "config: '" + key + "' must be a finite number");
  return v.get<double>();
}

}  // namespace

TrainConfig TrainConfig::FromJson(const nlohmann::json& j) {
  TrainConfig c;
  const std::set<std::string> known = [&] {
    std::set<std::string> k;
    const nlohmann::json defaults = c.ToJson();  // keep alive while iterating
    for (auto& [key, v] : defaults.items()) k.insert(key);
    k.insert("comment");
    return k;
  }();
  try {
    for (auto& [key, v] : j.items()) geodesc::Check(known.count(key) == 1, "config: unknown key '" + key + "'");
    c.name = j.value("name", c.name);
    std::string batch = j.value("batch", std::string("geometric"));
    geodesc::Check(batch == "geometric" || batch == "random", "config: batch must be geometric or random");
    c.batch = batch == "geometric" ? BatchKind::kGeometric : BatchKind::kRandom;
    std::string loss = j.value("loss", std::string("geodesc"));
    geodesc::Check(loss == "geodesc" || loss == "hardnet", "config: loss must be geodesc or hardnet");
    c.loss = loss == "geodesc" ? LossKind::kGeoDesc : LossKind::kHardNet;
    c.match_sets = Integer(j, "match_sets", c.match_sets);
    c.set_size = Integer(j, "set_size", c.set_size);
    c.random_batch = Integer(j, "random_batch", c.random_batch);
    c.alpha = Number(j, "alpha", c.alpha);
    c.lambda = Number(j, "lambda", c.lambda);
    c.use_e2 = j.value("use_e2", c.use_e2);
    c.margin = Number(j, "margin", c.margin);
    c.dropout = Number(j, "dropout", c.dropout);
    c.optimizer = ParseOptimizerKind(j.value("optimizer", std::string(OptimizerKindName(c.optimizer))));
    c.lr = Number(j, "lr", c.lr);
    c.weight_decay = Number(j, "weight_decay", c.weight_decay);
    c.lr_decay = Number(j, "lr_decay", c.lr_decay);
    c.lr_decay_every = Integer(j, "lr_decay_every", c.lr_decay_every);
    c.lr_linear_from = Integer(j, "lr_linear_from", c.lr_linear_from);
    c.steps = Integer(j, "steps", c.steps);
    c.seed = Integer(j, "seed", c.seed);
    c.include_too_similar = j.value("include_too_similar", c.include_too_similar);
    c.set_sampling.balanced = j.value("balanced_pairs", c.set_sampling.balanced);
    c.set_sampling.min_separation = Number(j, "set_min_separation", c.set_sampling.min_separation);
    c.window_k = Number(j, "window_k", c.window_k);
    c.augmentation.flip = j.value("augment_flip", c.augmentation.flip);
    c.augmentation.rotate90 = j.value("augment_rotate90", c.augmentation.rotate90);
    c.augmentation.photometric = j.value("augment_photometric", c.augmentation.photometric);
    c.augmentation.brightness = static_cast<float>(Number(j, "augment_brightness", c.augmentation.brightness));
    c.augmentation.contrast = static_cast<float>(Number(j, "augment_contrast", c.augmentation.contrast));
    c.augmentation.gamma = static_cast<float>(Number(j, "augment_gamma", c.augmentation.gamma));
    c.augmentation.noise = static_cast<float>(Number(j, "augment_noise", c.augmentation.noise));
    c.augmentation.jitter_shift = static_cast<float>(Number(j, "jitter_shift", c.augmentation.jitter_shift));
    c.augmentation.jitter_scale = static_cast<float>(Number(j, "jitter_scale", c.augmentation.jitter_scale));
    c.augmentation.jitter_rotation = static_cast<float>(Number(j, "jitter_rotation", c.augmentation.jitter_rotation));
    c.augmentation.jitter_anisotropy =
        static_cast<float>(Number(j, "jitter_anisotropy", c.augmentation.jitter_anisotropy));
    c.validation_scenes = j.value("validation_scenes", c.validation_scenes);
    c.validate_every = Integer(j, "validate_every", c.validate_every);
    c.checkpoint_every_s = Number(j, "checkpoint_every_s", c.checkpoint_every_s);
    c.snapshot_every = Integer(j, "snapshot_every", c.snapshot_every);
    c.threads = Integer(j, "threads", c.threads);
    std::string precision = j.value("precision", PrecisionName(c.precision));
    geodesc::Check(precision == "fp32" || precision == "bf16", "config: precision must be fp32 or bf16");
    c.precision = ParsePrecision(precision);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("config: ") + e.what());
  }
  c.Check();
  return c;
}

double ScheduledLearningRate(const TrainConfig& config, int step) {
  const auto stepped = [&](int s) { return config.lr * std::pow(config.lr_decay, s / config.lr_decay_every); };
  if (config.lr_linear_from < 0 || step < config.lr_linear_from) return stepped(step);
  const int from = config.lr_linear_from;
  return stepped(from) * static_cast<double>(config.steps - step) / (config.steps - from);
}

nlohmann::json ApplyConfigOverrides(nlohmann::json config, const std::vector<std::string>& overrides) {
  for (const std::string& kv : overrides) {
    const size_t eq = kv.find('=');
    Check(eq != std::string::npos && eq > 0, "--set " + kv + ": expected KEY=VALUE");
    const std::string key = kv.substr(0, eq), text = kv.substr(eq + 1);
    nlohmann::json value = nlohmann::json::parse(text, nullptr, false);
    config[key] = value.is_discarded() ? nlohmann::json(text) : value;
  }
  return config;
}

TrainConfig ReadTrainConfig(const std::string& path, const std::vector<std::string>& overrides) {
  nlohmann::json j = nlohmann::json::parse(ReadFileText(path), nullptr, false);
  Check(!j.is_discarded() && j.is_object(), path + ": not a JSON object");
  try {
    return TrainConfig::FromJson(ApplyConfigOverrides(j, overrides));
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
}

}  // namespace geodesc
