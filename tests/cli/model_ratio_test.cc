// The model's own ratio and DSP-SIFT through the CLI: a model's calibrated ratio
// (eval ratio --synthetic --store-in) is what match uses by default, for
// images and for feature files; DSP-SIFT is a descriptor kind like the others.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "features/feature_file.h"
#include "network/model_file.h"
#include "support/run_cli.h"
#include "support/test_images.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;
using testing::RunCli;

nlohmann::json ReadRatioTestJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class ModelRatioTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("model-ratio");
    fs::create_directories(dir_ + "/train");
    for (int i = 0; i < 2; ++i)
      cv::imwrite(dir_ + "/train/t" + std::to_string(i) + ".png", testing::TexturedImage(320, 240, 30 + i));
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

TEST_F(ModelRatioTest, TheCalibratedRatioTravelsWithTheModel) {
  const std::string cal = dir_ + "/cal.gdm";
  testing::RunResult r = RunCli("eval ratio --data '' --synthetic " + dir_ + "/train --warps 2 --max-keypoints 400 " +
                                "--store-in " + cal + " --json " + dir_ + "/r.json");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = ReadRatioTestJson(dir_ + "/r.json");
  EXPECT_EQ(j["synthetic_images"], 2);
  EXPECT_TRUE(j["descriptors"]["geodesc"]["data_sets"].contains("synthetic"));
  EXPECT_FALSE(j["descriptors"]["geodesc"]["data_sets"].contains("oxford"));
  const ModelFile m = ReadModelFile(cal);
  const double stored = m.card.at("matching_ratio").get<double>();
  EXPECT_NEAR(stored, j["matching_ratio"].get<double>(), 5e-4);
  EXPECT_GT(stored, 0.5);
  EXPECT_LT(stored, 1.0);
  EXPECT_FLOAT_EQ(m.matching_ratio(), static_cast<float>(stored));
  EXPECT_EQ(m.card.at("matching_ratio_calibration").at("baseline"), "sift");
  // The weights are those of the source model, in the same precision.
  const ModelFile source = ReadModelFile(std::string(GEODESC_SOURCE_DIR) + "/models/geodesc.gdm");
  EXPECT_EQ(m.stored_half, source.stored_half);
  EXPECT_EQ(m.tensors.at("conv3.weight").values, source.tensors.at("conv3.weight").values);

  r = RunCli("info " + cal);
  ASSERT_EQ(r.code, 0) << r.output;
  char expect[64];
  std::snprintf(expect, sizeof expect, "matching ratio: %.3f (calibrated: sift precision at 0.80", stored);
  EXPECT_NE(r.output.find(expect), std::string::npos) << r.output;

  // match: the model's ratio by default, --ratio over it.
  const std::string a = dir_ + "/train/t0.png", b = dir_ + "/train/t1.png";
  r = RunCli("match " + a + " " + b + " --model " + cal + " --max-keypoints 300 --json " + dir_ + "/m.json");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NEAR(ReadRatioTestJson(dir_ + "/m.json")["ratio"].get<double>(), stored, 1e-6);
  r = RunCli("match " + a + " " + b + " --model " + cal + " --ratio 0.7 --max-keypoints 300 --json " + dir_ + "/m.json");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NEAR(ReadRatioTestJson(dir_ + "/m.json")["ratio"].get<double>(), 0.7, 1e-6);
  // Feature files do not store the ratio: the --model that made them gives it.
  r = RunCli("extract --model " + cal + " --max-keypoints 300 --out " + dir_ + "/f " + a + " " + b);
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunCli("match " + dir_ + "/f/t0.png.gdf " + dir_ + "/f/t1.png.gdf --model " + cal + " --json " + dir_ + "/m.json");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NEAR(ReadRatioTestJson(dir_ + "/m.json")["ratio"].get<double>(), stored, 1e-6);
  // The shipped model: its own ratio if its card has one, else 0.89.
  r = RunCli("match " + a + " " + b + " --max-keypoints 300 --json " + dir_ + "/m.json");
  ASSERT_EQ(r.code, 0) << r.output;
  const float shipped = source.matching_ratio() > 0 ? source.matching_ratio() : 0.89f;
  EXPECT_NEAR(ReadRatioTestJson(dir_ + "/m.json")["ratio"].get<double>(), shipped, 1e-6);
}

TEST_F(ModelRatioTest, CalibrationRefusesTheEvaluationSetsAndOtherDescriptors) {
  testing::RunResult r = RunCli("eval ratio --synthetic " + dir_ + "/train --store-in " + dir_ + "/x.gdm");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("calibrates on --synthetic and --sfm data only"), std::string::npos) << r.output;
  r = RunCli("eval ratio --descriptor rootsift --data '' --synthetic " + dir_ + "/train --store-in " + dir_ + "/x.gdm");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("--store-in needs --descriptor geodesc"), std::string::npos) << r.output;
  r = RunCli("eval ratio --data '' --synthetic " + dir_ + "/nothing");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("nothing: no such image or folder"), std::string::npos) << r.output;
  // --sfm takes prepared scenes (geodesc prepare --work), not image folders.
  r = RunCli("eval ratio --data '' --sfm " + dir_ + "/train --store-in " + dir_ + "/x.gdm");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("train: not a prepared scene (no dataset/summary.json; --sfm)"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir_ + "/x.gdm"));
}

TEST_F(ModelRatioTest, DspSiftIsADescriptorKind) {
  const std::string a = dir_ + "/train/t0.png", b = dir_ + "/train/t1.png";
  testing::RunResult r = RunCli("extract --descriptor dspsift --max-keypoints 300 --out " + dir_ + "/f " + a);
  ASSERT_EQ(r.code, 0) << r.output;
  const FeatureSet f = ReadFeatureFile(dir_ + "/f/t0.png.gdf");
  EXPECT_EQ(f.kind, DescriptorKind::kDspSift);
  EXPECT_GT(f.size(), 100u);
  r = RunCli("match " + a + " " + a + " --descriptor dspsift --max-keypoints 300 --json " + dir_ + "/m.json");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json m = ReadRatioTestJson(dir_ + "/m.json");
  EXPECT_EQ(m["descriptor"], "dspsift");
  EXPECT_NEAR(m["ratio"].get<double>(), 0.8, 1e-6);
  EXPECT_GT(m["inliers"].get<int>(), 100);  // an image against itself
  r = RunCli("match " + dir_ + "/f/t0.png.gdf " + a + " --max-keypoints 300");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("dspsift descriptors but"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace geodesc
