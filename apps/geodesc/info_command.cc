#include <algorithm>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "features/feature_file.h"
#include "matching/pair_matcher.h"
#include "network/descriptor_network.h"
#include "util/error.h"

namespace geodesc::cli {

namespace {

// One card value for scripts: a string or number as is, an array of them one
// per line, anything else as JSON.
void PrintCardValue(const nlohmann::json& card, const std::string& pointer, const std::string& path) {
  nlohmann::json::json_pointer p;
  try {
    p = nlohmann::json::json_pointer(pointer);
  } catch (const nlohmann::json::exception&) {
    throw Error("--get '" + pointer + "': not a JSON pointer (e.g. /steps or /config/validation_scenes)");
  }
  Check(card.contains(p), path + ": its card has no '" + pointer + "'");
  const nlohmann::json& v = card.at(p);
  auto scalar = [](const nlohmann::json& x) { return x.is_string() ? x.get<std::string>() : x.dump(); };
  if (v.is_array() && std::all_of(v.begin(), v.end(), [](const nlohmann::json& x) { return x.is_primitive(); })) {
    for (const auto& x : v) std::cout << scalar(x) << "\n";
  } else {
    std::cout << (v.is_primitive() ? scalar(v) : v.dump(2)) << "\n";
  }
}

std::string cv_format(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.2f", v);
  return s;
}

// "NAME, STEPS of BUDGET training steps": the card's figures a user asks for first.
std::string TrainingSummary(const ModelFile& m) {
  std::string s = (m.name().empty() ? std::string("unnamed") : m.name()) + ", " + std::to_string(m.steps());
  const auto budget = nlohmann::json::json_pointer("/config/steps");
  if (m.card.contains(budget) && m.card.at(budget).is_number_integer())
    s += " of " + std::to_string(m.card.at(budget).get<int64_t>());
  return s + " training steps";
}

// "0.845 (calibrated: ...)" or the fallback when the card has none.
std::string MatchingRatio(const ModelFile& m) {
  char s[64];
  if (m.matching_ratio() <= 0) {
    std::snprintf(s, sizeof s, "%.2f (none calibrated for this model: the default)", kFallbackGeoDescRatio);
    return s;
  }
  std::snprintf(s, sizeof s, "%.3f", m.matching_ratio());
  std::string out = s;
  const auto c = m.card.find("matching_ratio_calibration");
  if (c != m.card.end() && c->is_object())
    out += " (calibrated: " + c->value("baseline", std::string("?")) + " precision at " +
           cv_format(c->value("baseline_ratio", 0.0)) + " on " + c->value("data", std::string("?")) + ")";
  return out;
}

std::string WeightScales(const ModelFile& m) {
  std::string s;
  char cell[32];
  for (const auto& [name, scale] : ConvWeightScales(m)) {
    std::snprintf(cell, sizeof cell, "%s%s %.2f", s.empty() ? "" : ", ", name.c_str(), scale);
    s += cell;
  }
  return s;
}

// A feature file's header: what made its descriptors, so that a user can tell
// why two files will not match (pair_matcher.h's CheckComparable).
void PrintFeatureFile(const std::string& path, bool id_only) {
  const FeatureSet f = ReadFeatureFile(path);
  if (id_only) {
    std::cout << f.model_id << "\n";
    return;
  }
  char ratio[64];
  std::snprintf(ratio, sizeof ratio, f.model_ratio > 0 ? "%.3f (the model's, stored with the features)" : "%.2f (the %s default)",
                f.model_ratio > 0 ? f.model_ratio : DefaultRatio(f.kind, 0), DescriptorKindName(f.kind));
  std::cout << "features:       " << path << "\n"
            << "descriptor:     " << DescriptorKindName(f.kind) << ", "
            << (f.descriptors.empty() ? 128 : f.descriptors.cols) << "-d " << (f.quantized() ? "uint8" : "float32")
            << "\n"
            << "model:          " << (f.model_id.empty() ? "none" : f.model_id) << "\n"
            << "described on:   " << f.description.Name() << "\n"
            << "keypoints:      " << f.size() << " in a " << f.image_width << "x" << f.image_height << " image\n"
            << "matching ratio: " << ratio << std::endl;
}

}  // namespace

void RegisterInfo(CLI::App& app) {
  auto model = std::make_shared<std::string>();
  auto get = std::make_shared<std::string>();
  auto id_only = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "info", "Print a model file's metadata (default: the shipped model), or what made a .gdf feature file");
  cmd->add_option("MODEL", *model, "model file (.gdm) or feature file (.gdf)");
  cmd->add_option("--get", *get, "print only this card value, a JSON pointer (/steps, /config/validation_scenes)");
  // The id is a hash of the file's contents, not a card value, so it has its own flag.
  cmd->add_flag("--id", *id_only, "print only the model id (16 hex digits)")->excludes("--get");
  cmd->callback([model, get, id_only] {
    std::string path = model->empty() ? DefaultModelPath() : *model;
    if (IsFeatureFile(path)) {
      Check(get->empty(), "--get reads a model's card; " + path + " is a feature file");
      return PrintFeatureFile(path, *id_only);
    }
    ModelFile m = LoadModel(path);
    if (*id_only) {
      std::cout << m.id << "\n";
      return;
    }
    if (!get->empty()) return PrintCardValue(m.card, *get, path);
    size_t weights = 0;
    for (const auto& [name, t] : m.tensors)
      if (name.find("weight") != std::string::npos) weights += t.values.size();
    std::cout << "model:          " << path << "\n"
              << "id:             " << m.id << "\n"
              << "architecture:   " << m.architecture << " (" << weights << " weights)\n"
              << "patch:          " << m.patch_size << "x" << m.patch_size << ", window k = " << m.window_k
              << " sigma, sampled at blur " << m.level_blur << " sigma\n"
              << "standardization: " << m.standardization << "\n"
              << "weight scale:   " << WeightScales(m) << " (conv RMS / initial RMS)\n"
              << "descriptor:     " << m.descriptor_dim << "-d float, unit norm\n"
              << "trained:        " << TrainingSummary(m) << "\n"
              << "matching ratio: " << MatchingRatio(m) << "\n"
              << "card:\n" << m.card.dump(2) << std::endl;
  });
}

}  // namespace geodesc::cli
