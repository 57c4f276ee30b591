// Smoke runs of every `geodesc eval` benchmark on small generated inputs:
// each command runs, writes its JSON (and plot), and the figures are sane.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "colmap/colmap_runner.h"
#include "evaluation/ground_truth_cameras.h"
#include "support/run_cli.h"
#include "support/synthetic_scene.h"
#include "support/test_images.h"
#include "support/tiny_scene.h"
#include "network/l2net.h"
#include "network/model_file.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;
using testing::RunCli;

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class EvalTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("eval"); }
  void TearDown() override { fs::remove_all(dir_); }

  // An Oxford-style sequence: img1 and five rotated / scaled copies with their homographies.
  std::string MakeSequence() {
    testing::WriteHomographySequence(dir_ + "/oxford/synth", 360, 280, 5, 6.0, 0.04);
    return dir_ + "/oxford";
  }

  // A Strecha-style scene folder (images/, gt_dense_cameras/) rendered with known cameras.
  std::string MakeStrechaScene(int views) {
    testing::SyntheticSceneOptions o;
    o.num_views = views;
    testing::SyntheticScene scene = testing::RenderRoomCorner(o);
    const std::string root = dir_ + "/strecha/corner";
    WriteSceneImages(scene, root + "/images");
    fs::create_directories(root + "/gt_dense_cameras");
    for (const testing::SyntheticView& v : scene.views) {
      GroundTruthCamera c;
      c.K = v.K;
      c.R_world_to_camera = v.R;
      c.center = v.Center();
      c.width = o.width;
      c.height = o.height;
      WriteStrechaCamera(c, root + "/gt_dense_cameras/" + v.name + ".camera");
    }
    return root;
  }

  std::string dir_;
};

TEST_F(EvalTest, SfmReconstructsASyntheticSceneAndMeasuresItsCameras) {
  if (colmap::FindColmapOrEmpty().empty()) GTEST_SKIP() << "colmap is not installed";
  const std::string scene = MakeStrechaScene(6);
  testing::RunResult r = RunCli("eval sfm --descriptor sift --images " + scene + " --work " + dir_ + "/w --json " +
                                dir_ + "/sfm.json --plot " + dir_ + "/sfm.png");
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json j = ReadJson(dir_ + "/sfm.json");
  EXPECT_EQ(j["benchmark"], "sfm");
  EXPECT_EQ(j["images"], 6);
  EXPECT_FALSE(j["quantized"].get<bool>());
  EXPECT_FALSE(j.contains("model"));  // SIFT: no model to name
  EXPECT_GE(j["registered_images"].get<int>(), 5);
  EXPECT_GT(j["sparse_points"].get<int>(), 200);
  ASSERT_TRUE(j.contains("camera_accuracy"));
  // Rendered views, exact cameras: the reconstruction agrees to a small fraction of the 3.6 m radius.
  EXPECT_LT(j["camera_accuracy"]["median_position_error"].get<double>(), 0.05);
  EXPECT_LT(j["camera_accuracy"]["median_rotation_error_deg"].get<double>(), 0.5);
  EXPECT_EQ(cv::imread(dir_ + "/sfm.png").cols, 900);
  // The same work folder is not reused silently.
  r = RunCli("eval sfm --descriptor sift --images " + scene + " --work " + dir_ + "/w");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("exists already"), std::string::npos) << r.output;
}

TEST_F(EvalTest, RatioCompactnessAndReport) {
  const std::string oxford = MakeSequence();
  const std::string scene = MakeStrechaScene(3);
  fs::create_directories(dir_ + "/results");
  testing::RunResult r =
      RunCli("eval ratio --descriptor rootsift --max-keypoints 600 --data " + oxford + " --strecha " + scene +
             " --json " + dir_ + "/results/ratio.json --plot " + dir_ + "/results/ratio.png");
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json j = ReadJson(dir_ + "/results/ratio.json");
  EXPECT_GT(j["descriptors"]["sift"]["samples"].get<int>(), 1000);
  EXPECT_TRUE(j["descriptors"]["sift"]["data_sets"].contains("corner"));
  EXPECT_EQ(j["descriptors"]["sift"]["data_sets"]["corner"]["image_pairs"], 2);  // 3 images in a chain
  const double p = j["baseline_precision"].get<double>();
  EXPECT_GT(p, 0.5);  // easy synthetic pairs
  EXPECT_LE(p, 1.0);
  EXPECT_GT(j["matching_ratio"].get<double>(), 0.5);
  // The correct matches each has at that precision: the baseline's are its curve's at its own ratio.
  size_t sift_at_08 = 0;
  for (const auto& point : j["descriptors"]["sift"]["curve"])
    if (std::abs(point["ratio"].get<double>() - 0.8) < 1e-6) sift_at_08 = point["correct"].get<size_t>();
  EXPECT_GT(sift_at_08, 0u);
  EXPECT_EQ(j["correct_at_baseline_precision"]["sift"].get<size_t>(), sift_at_08);
  EXPECT_GT(j["correct_at_baseline_precision"]["rootsift"].get<size_t>(), 0u);
  EXPECT_NE(r.output.find("correct matches at that precision: sift " + std::to_string(sift_at_08) + ", rootsift "),
            std::string::npos) << r.output;
  EXPECT_TRUE(fs::file_size(dir_ + "/results/ratio.png") > 1000);

  r = RunCli("eval compactness --descriptor sift --images " + oxford + " --json " + dir_ +
             "/results/compactness.json --plot " + dir_ + "/results/compactness.png");
  ASSERT_EQ(r.code, 0) << r.output;
  j = ReadJson(dir_ + "/results/compactness.json");
  EXPECT_EQ(j["images"], 6);
  const int dim = j["compact_dim"].get<int>();
  EXPECT_GT(dim, 5);
  EXPECT_LT(dim, 128);
  ASSERT_EQ(j["cumulative_share"].size(), 128u);
  EXPECT_NEAR(j["cumulative_share"][127].get<double>(), 1.0, 1e-9);

  r = RunCli("eval report --results " + dir_ + "/results --out " + dir_ + "/RESULTS.md");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(dir_ + "/RESULTS.md");
  const std::string md((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(md.find("## Ratio criterion"), std::string::npos);
  EXPECT_NE(md.find("## Compactness"), std::string::npos);
  EXPECT_NE(md.find("| SIFT | "), std::string::npos) << md;
  EXPECT_NE(md.find("ratio.png"), std::string::npos);
}

TEST_F(EvalTest, HomographyOnAGeneratedSequence) {
  const std::string oxford = MakeSequence();
  testing::RunResult r = RunCli("eval homography --descriptor sift --max-keypoints 800 --data " + oxford +
                                " --json " + dir_ + "/h.json --plot " + dir_ + "/h.png");
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json j = ReadJson(dir_ + "/h.json");
  EXPECT_EQ(j["benchmark"], "homography");
  EXPECT_EQ(j["overall"]["pairs"], 5);
  // Rotations of 6-30 degrees with mild scaling of a sharp texture: SIFT matches most keypoints.
  EXPECT_GT(j["overall"]["matching_score"].get<double>(), 0.3);
  EXPECT_GT(j["overall"]["recall"].get<double>(), 0.5);
  EXPECT_LE(j["overall"]["recall"].get<double>(), 1.0);
  EXPECT_EQ(cv::imread(dir_ + "/h.png").cols, 900);
}

TEST_F(EvalTest, MissingDataIsAClearError) {
  testing::RunResult r = RunCli("eval ratio --descriptor sift --no-strecha --data " + dir_ + "/nowhere");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("nowhere: no such directory"), std::string::npos) << r.output;
  r = RunCli("eval compactness --descriptor sift --images " + dir_ + "/nowhere");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("no such image folder"), std::string::npos) << r.output;
  r = RunCli("eval report --results " + dir_ + "/nowhere --out " + dir_ + "/R.md");
  EXPECT_EQ(r.code, 1);
  EXPECT_FALSE(fs::exists(dir_ + "/R.md"));
}

// --out has no default: a report of some sections must not replace the whole docs/RESULTS.md.
TEST_F(EvalTest, ReportNeedsAnOutputPath) {
  fs::create_directories(dir_ + "/results");
  testing::RunResult r = RunCli("eval report --results " + dir_ + "/results");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("--out is required"), std::string::npos) << r.output;
}

TEST_F(EvalTest, PatchesOnPreparedScenes) {
  testing::WriteTinyScene(dir_ + "/scene", "tiny", 40, 3, 1);  // window k = 12
  auto r = RunCli("eval patches --data " + dir_ + "/scene --descriptor sift --set-size 8 --json " + dir_ +
                  "/sift.json --plot " + dir_ + "/sift.png");
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json j = ReadJson(dir_ + "/sift.json");
  EXPECT_EQ(j["benchmark"], "patches");
  EXPECT_EQ(j["metrics"]["positives"], 40);
  // The tiny scene's observations are shifted crops of one texture per track: SIFT separates them well.
  EXPECT_LT(j["metrics"]["fpr95"].get<double>(), 0.5);
  EXPECT_GT(j["metrics"]["matchset_accuracy"].get<double>(), 0.5);
  EXPECT_GE(j["compact_dim"].get<int>(), 1);
  EXPECT_LE(j["compact_dim"].get<int>(), 128);
  EXPECT_TRUE(fs::exists(dir_ + "/sift.png"));
  // uint8 descriptors: the same pairs, figures within a quantisation step of the float ones.
  r = RunCli("eval patches --data " + dir_ + "/scene --descriptor sift --set-size 8 --quantize --json " + dir_ +
             "/sift-u8.json");
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json u = ReadJson(dir_ + "/sift-u8.json");
  EXPECT_TRUE(u["quantized"].get<bool>());
  EXPECT_FALSE(j["quantized"].get<bool>());
  EXPECT_EQ(u["metrics"]["positives"], 40);
  EXPECT_NEAR(u["metrics"]["average_precision"].get<double>(), j["metrics"]["average_precision"].get<double>(), 0.05);

  WriteModelFile(dir_ + "/random.gdm", RandomL2NetModel(1, 12.0), true);
  r = RunCli("eval patches --data " + dir_ + "/scene --model " + dir_ + "/random.gdm --set-size 8 --json " + dir_ +
             "/random.json");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(ReadJson(dir_ + "/random.json")["model_steps"], 0);

  WriteModelFile(dir_ + "/k21.gdm", RandomL2NetModel(1, 21.21), true);
  r = RunCli("eval patches --data " + dir_ + "/scene --model " + dir_ + "/k21.gdm");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("window k"), std::string::npos) << r.output;
  r = RunCli("eval patches --data " + dir_ + "/nowhere");
  EXPECT_NE(r.code, 0);
  EXPECT_FALSE(r.output.empty());
}

}  // namespace
}  // namespace geodesc
