#include "training/train_config.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "support/error_of.h"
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
  EXPECT_EQ(TrainConfig::FromJson(c.ToJson()).ToJson(), c.ToJson());
  EXPECT_EQ(TrainConfig::FromJson(c.ToJson()).optimizer, OptimizerKind::kAdamW);
  // Configurations written before the key existed use Adam, as they did.
  EXPECT_EQ(TrainConfig::FromJson(nlohmann::json::object()).optimizer, OptimizerKind::kAdam);
  EXPECT_EQ(TrainConfig::FromJson(c.ToJson()).precision, Precision::kBf16);
  // Configurations written before the key existed train in fp32.
  EXPECT_EQ(TrainConfig::FromJson(nlohmann::json::object()).precision, Precision::kFp32);
}

TEST(TrainConfig, ShippedConfigurationsParse) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(GEODESC_SOURCE_DIR) + "/configs")) {
    if (e.path().extension() != ".json") continue;
    EXPECT_NO_THROW(ReadTrainConfig(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 5);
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
           {R"({"optimizer": "sgd"})", "optimizer must be adam or adamw"}}) {
    const std::string err =
        testing::ErrorOf([&] { TrainConfig::FromJson(nlohmann::json::parse(c.json)); });
    EXPECT_NE(err.find(c.message), std::string::npos) << c.json << " -> " << err;
  }
}

}  // namespace
}  // namespace geodesc
