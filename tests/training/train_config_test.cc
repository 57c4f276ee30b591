#include "training/train_config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <sstream>

#include "evaluation/study_report.h"
#include "support/error_of.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {
namespace {

TEST(TrainConfig, RoundTripsThroughJson) {
  TrainConfig c;
  c.steps = 1234;
  c.seed = 18446744073709551615ull;  // the largest seed survives
  c.validation_scenes = {"x"};
  c.precision = Precision::kBf16;
  c.optimizer = OptimizerKind::kAdamW;
  c.snapshot_every = 250;
  c.lr_linear_from = 1000;
  c.dropout = 0.3;
  EXPECT_EQ(TrainConfig::FromJson(c.ToJson()).ToJson(), c.ToJson());
  // Configurations written before the key existed train the paper's tower, without dropout.
  EXPECT_EQ(TrainConfig::FromJson(nlohmann::json::object()).dropout, 0.0);
  EXPECT_EQ(TrainConfig::FromJson(c.ToJson()).optimizer, OptimizerKind::kAdamW);
  // Configurations written before the key existed use Adam, as they did.
  EXPECT_EQ(TrainConfig::FromJson(nlohmann::json::object()).optimizer, OptimizerKind::kAdam);
  EXPECT_EQ(TrainConfig::FromJson(c.ToJson()).precision, Precision::kBf16);
  // Configurations written before the key existed train in fp32.
  EXPECT_EQ(TrainConfig::FromJson(nlohmann::json::object()).precision, Precision::kFp32);
}

TEST(TrainConfig, LearningRateStepsDownThenFallsLinearlyToZero) {
  TrainConfig c;
  c.lr = 1e-3;
  c.lr_decay = 0.5;
  c.lr_decay_every = 10;
  c.steps = 40;
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(c, 0), 1e-3);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(c, 9), 1e-3);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(c, 10), 5e-4);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(c, 39), 1.25e-4);  // off: the step decay alone
  c.lr_linear_from = 20;  // from 2.5e-4 at step 20 to 0 at step 40
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(c, 19), 5e-4);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(c, 20), 2.5e-4);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(c, 30), 1.25e-4);  // no step decay once linear
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(c, 39), 2.5e-4 / 20);
  c.lr_linear_from = 0;  // HardNet's: linear over the whole run
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(c, 0), 1e-3);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(c, 30), 2.5e-4);
  // Configurations written before the key existed keep the step decay.
  EXPECT_EQ(TrainConfig::FromJson(nlohmann::json::object()).lr_linear_from, -1);
}

TEST(TrainConfig, ShippedConfigurationsParse) {
  int n = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(std::string(GEODESC_SOURCE_DIR) + "/configs")) {
    if (e.path().extension() != ".json") continue;
    EXPECT_NO_THROW(ReadTrainConfig(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(TrainConfig, OverridesReplaceKeysAsJsonOrString) {
  nlohmann::json base = {{"name", "ref"}, {"steps", 3000}, {"optimizer", "adam"}};
  nlohmann::json j = ApplyConfigOverrides(
      base, {"optimizer=adamw", "jitter_shift=2.5", "validation_scenes=[\"a\",\"b\"]", "balanced_pairs=true"});
  TrainConfig c = TrainConfig::FromJson(j);
  EXPECT_EQ(c.optimizer, OptimizerKind::kAdamW);
  EXPECT_EQ(c.augmentation.jitter_shift, 2.5f);
  EXPECT_EQ(c.validation_scenes, (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(c.set_sampling.balanced);
  EXPECT_EQ(c.steps, 3000);  // untouched keys stay
  EXPECT_EQ(c.name, "ref");
  EXPECT_NE(testing::ErrorOf([&] { ApplyConfigOverrides(base, {"optimizer"}); }).find("expected KEY=VALUE"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { ApplyConfigOverrides(base, {"=3"}); }).find("expected KEY=VALUE"),
            std::string::npos);
  // A misspelt key is still refused by the configuration, not trained with a default.
  EXPECT_NE(testing::ErrorOf([&] { TrainConfig::FromJson(ApplyConfigOverrides(base, {"optimiser=adamw"})); })
                .find("unknown key 'optimiser'"),
            std::string::npos);
}

// Every row of the training study makes a valid configuration: a typo in
// configs/study/rows.txt fails here, not hours into scripts/study.sh.
TEST(TrainConfig, StudyRowsMakeValidConfigurations) {
  const std::string dir = std::string(GEODESC_SOURCE_DIR) + "/configs/study";
  std::istringstream rows(ReadFileText(dir + "/rows.txt"));
  const nlohmann::json reference = nlohmann::json::parse(ReadFileText(dir + "/reference.json"));
  std::set<std::string> names;
  std::vector<std::pair<std::string, std::string>> against;  // row, the row it names as its comparator
  for (std::string line; std::getline(rows, line);) {
    std::istringstream words(line);
    std::string name, data;
    if (!(words >> name) || name[0] == '#') continue;
    ASSERT_TRUE(words >> data) << line;
    EXPECT_TRUE(data == "all" || data == "ten" || data == "warps" || data == "k12" || data == "blur0.5") << line;
    if (names.empty()) EXPECT_EQ(name, "reference");  // the first row, what the others are measured against
    EXPECT_TRUE(names.insert(name).second) << "row " << name << " twice";
    std::vector<std::string> overrides;
    for (std::string kv; words >> kv;) {
      if (kv.rfind(kStudyAgainstPrefix, 0) == 0) {
        against.emplace_back(name, kv.substr(kStudyAgainstPrefix.size()));  // not a key: the table's comparator
        continue;
      }
      overrides.push_back(kv);
    }
    EXPECT_NO_THROW(TrainConfig::FromJson(ApplyConfigOverrides(reference, overrides)).Check()) << line;
    // The reference and its re-runs (reference-*: the spread between runs)
    // change nothing; a row on the same data changes something.
    const bool is_reference = name.rfind("reference", 0) == 0;
    if (is_reference) EXPECT_TRUE(overrides.empty() && data == "all") << line;
    if (!is_reference && data == "all") EXPECT_FALSE(overrides.empty()) << "a row that changes nothing: " << line;
  }
  EXPECT_GE(names.size(), 10u);
  for (const auto& [row, other] : against) {
    EXPECT_TRUE(names.count(other) == 1 && other != row) << row << ": against=" << other << " names no other row";
  }
}

TEST(TrainConfig, OutOfRangeOrFractionalIntegersAreClearErrors) {
  struct Case {
    const char* json;
    const char* message;
  };
  for (const Case& c : std::vector<Case>{
           {R"({"steps": 1e30})", "'steps' must be an integer"},
           {R"({"steps": 2.5})", "'steps' must be an integer"},
           {R"({"steps": 4294967296})", "'steps' is out of range"},
           {R"({"set_size": -5})", "batch sizes too small"},
           {R"({"seed": -1})", "'seed' is out of range"},
           {R"({"threads": "4"})", "'threads' must be an integer"},
           {R"({"lr": "fast"})", "'lr' must be a finite number"},
           {R"({"lr": -1})", "invalid learning-rate schedule"},
           {R"({"alpha": 1.5})", "alpha must be in (0, 1)"},
           {R"({"stepz": 10})", "unknown key 'stepz'"},
           {R"({"batch": "tiny"})", "batch must be geometric or random"},
           {R"({"precision": "fp16"})", "precision must be fp32 or bf16"},
           {R"({"precision": "auto"})", "precision must be fp32 or bf16"},
           {R"({"optimizer": "sgd"})", "optimizer must be adam or adamw"},
           {R"({"snapshot_every": -1})", "snapshot_every must be >= 0"},
           {R"({"dropout": 1})", "dropout must be in [0, 1)"},
           {R"({"dropout": -0.1})", "dropout must be in [0, 1)"},
           {R"({"lr_linear_from": -2})", "lr_linear_from must be -1 (off) or a step in [0, steps)"},
           {R"({"steps": 100, "lr_linear_from": 100})", "lr_linear_from must be -1"}}) {
    const std::string err =
        testing::ErrorOf([&] { TrainConfig::FromJson(nlohmann::json::parse(c.json)); });
    EXPECT_NE(err.find(c.message), std::string::npos) << c.json << " -> " << err;
  }
}

}  // namespace
}  // namespace geodesc
