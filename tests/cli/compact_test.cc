// Compact descriptors through the CLI: train-pca writes a model's PCA side file
// from training images (never the evaluation data), --dims then gives compact
// descriptors in extract and match.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "features/descriptor_pca.h"
#include "features/feature_file.h"
#include "network/model_file.h"
#include "support/run_cli.h"
#include "support/test_images.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;
using testing::RunCli;

nlohmann::json ReadCompactTestJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class CompactTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("compact");
    for (int s = 0; s < 2; ++s) {
      fs::create_directories(dir_ + "/train/scene" + std::to_string(s));
      for (int i = 0; i < 2; ++i)
        cv::imwrite(dir_ + "/train/scene" + std::to_string(s) + "/i" + std::to_string(i) + ".png",
                    testing::TexturedImage(320, 240, 40 + 2 * s + i));
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

TEST_F(CompactTest, TrainPcaThenCompactDescriptors) {
  // A copy of the shipped model, so that its side file lands in the temporary folder.
  const std::string model = dir_ + "/m.gdm";
  fs::copy_file(std::string(GEODESC_SOURCE_DIR) + "/models/geodesc.gdm", model);
  testing::RunResult r = RunCli("train-pca --model " + model + " --images " + dir_ + "/train/scene0 " + dir_ +
                                "/train/scene1 --per-folder 2 --per-image 100 --max-keypoints 500");
  ASSERT_EQ(r.code, 0) << r.output;
  const DescriptorPca pca = ReadDescriptorPca(dir_ + "/m.pca");
  EXPECT_EQ(pca.model_id, ReadModelFile(model).id);
  EXPECT_EQ(pca.images, 4u);
  EXPECT_EQ(pca.samples, 400u);
  EXPECT_NE(r.output.find("variance kept: 64 dims"), std::string::npos) << r.output;

  const std::string a = dir_ + "/train/scene0/i0.png", b = dir_ + "/train/scene0/i1.png";
  r = RunCli("extract --model " + model + " --dims 32 --quantize --max-keypoints 300 --out " + dir_ + "/f " + a + " " + b);
  ASSERT_EQ(r.code, 0) << r.output;
  const FeatureSet f = ReadFeatureFile(dir_ + "/f/i0.png.gdf");
  EXPECT_EQ(f.descriptors.cols, 32);
  EXPECT_TRUE(f.quantized());
  r = RunCli("match " + a + " " + a + " --model " + model + " --dims 64 --max-keypoints 300 --json " + dir_ + "/m.json");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json m = ReadCompactTestJson(dir_ + "/m.json");
  EXPECT_EQ(m["dims"], 64);
  EXPECT_GT(m["inliers"].get<int>(), 100);  // an image against itself
  // 32-d features against 128-d ones: refused.
  r = RunCli("match " + dir_ + "/f/i0.png.gdf " + b + " --model " + model + " --max-keypoints 300");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("different descriptor dimensions"), std::string::npos) << r.output;
}

TEST_F(CompactTest, PcaErrorsAreClear) {
  const std::string a = dir_ + "/train/scene0/i0.png";
  // The shipped model's side file may exist; another model's never matches: a copy with a changed card.
  const std::string other = dir_ + "/other.gdm";
  ModelFile m = ReadModelFile(std::string(GEODESC_SOURCE_DIR) + "/models/geodesc.gdm");
  m.card["name"] = "other";
  WriteModelFile(other, m, m.stored_half);
  testing::RunResult r = RunCli("extract --model " + other + " --dims 64 --out " + dir_ + "/f " + a);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("other.pca: no PCA for this model"), std::string::npos) << r.output;
  // A PCA of one model is refused for another.
  fs::copy_file(std::string(GEODESC_SOURCE_DIR) + "/models/geodesc.gdm", dir_ + "/m.gdm");
  ASSERT_EQ(RunCli("train-pca --model " + dir_ + "/m.gdm --images " + dir_ + "/train/scene0 --per-image 200 "
                   "--max-keypoints 300").code, 0);
  r = RunCli("extract --model " + other + " --pca " + dir_ + "/m.pca --dims 64 --out " + dir_ + "/f " + a);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("fitted on the descriptors of model"), std::string::npos) << r.output;
  r = RunCli("extract --descriptor sift --dims 64 --out " + dir_ + "/f " + a);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("applies to --descriptor geodesc only"), std::string::npos) << r.output;
  // Never on the evaluation data.
  const std::string eval = std::string(GEODESC_SOURCE_DIR) + "/../shared/data/eval/oxford/graf";
  r = RunCli("train-pca --model " + dir_ + "/m.gdm --images " + eval + " --out " + dir_ + "/e.pca");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("inside the evaluation data"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ + "/e.pca"));
}

}  // namespace
}  // namespace geodesc
