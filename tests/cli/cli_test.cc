// End-to-end tests of the geodesc program: what a user types, what comes out.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "colmap/colmap_runner.h"
#include "colmap/database.h"
#include "features/feature_file.h"
#include "network/l2net.h"
#include "network/model_file.h"
#include "support/synthetic_scene.h"
#include "support/test_images.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

struct RunResult {
  int code;
  std::string output;
};

RunResult RunCli(const std::string& args) {
  std::string cmd = std::string(GEODESC_CLI_PATH) + " " + args + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), pipe)) > 0) out.append(buf, n);
  int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("cli");
    cv::Mat a = testing::TexturedImage(480, 360, 21);
    // B: A rotated by 25 degrees and scaled by 0.9 about its centre.
    H_ = cv::getRotationMatrix2D(cv::Point2f(240, 180), 25, 0.9);
    cv::Mat b;
    cv::warpAffine(a, b, H_, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    cv::imwrite(dir_ + "/a.png", a);
    cv::imwrite(dir_ + "/b.png", b);
    cv::Mat H3 = cv::Mat::eye(3, 3, CV_64F);
    H_.copyTo(H3.rowRange(0, 2));
    cv::FileStorage fs(dir_ + "/H.xml", cv::FileStorage::WRITE);
    fs << "H12" << H3;
    fs.release();
    WriteModelFile(dir_ + "/random.gdm", RandomL2NetModel(1, 12.0), true);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::vector<std::string> Files() {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) out.push_back(e.path().string());
    return out;
  }
  std::string dir_;
  cv::Mat H_;
};

TEST_F(CliTest, MatchSiftWritesJsonAndPicture) {
  RunResult r = RunCli("match --descriptor sift --geometry homography --gt-homography " + dir_ + "/H.xml --json " +
                    dir_ + "/m.json --viz " + dir_ + "/m.png " + dir_ + "/a.png " + dir_ + "/b.png");
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json j = nlohmann::json::parse(ReadFileText(dir_ + "/m.json"));
  EXPECT_GT(j["keypoints_a"].get<int>(), 500);
  EXPECT_GT(j["putative"].get<int>(), 200);
  EXPECT_GT(j["inliers"].get<int>(), 150);
  // Most putative matches are correct under the true homography.
  EXPECT_GT(j["correct"].get<double>(), 0.8 * j["putative"].get<double>());
  cv::Mat viz = cv::imread(dir_ + "/m.png");
  EXPECT_EQ(viz.cols, 960);
}

TEST_F(CliTest, ExtractThenMatchFeatureFilesWithAModel) {
  RunResult r = RunCli("extract --model " + dir_ + "/random.gdm --quantize --max-keypoints 300 --out " + dir_ +
                    "/feat " + dir_ + "/a.png " + dir_ + "/b.png");
  ASSERT_EQ(r.code, 0) << r.output;
  FeatureSet f = ReadFeatureFile(dir_ + "/feat/a.png.gdf");
  EXPECT_EQ(f.size(), 300u);
  EXPECT_TRUE(f.quantized());
  EXPECT_EQ(f.kind, DescriptorKind::kGeoDesc);
  EXPECT_FALSE(f.model_id.empty());
  r = RunCli("match --json " + dir_ + "/f.json " + dir_ + "/feat/a.png.gdf " + dir_ + "/feat/b.png.gdf");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(ReadFileText(dir_ + "/f.json"))["keypoints_a"], 300);
  // SIFT features are not matched against GeoDesc ones.
  ASSERT_EQ(RunCli("extract --descriptor sift --out " + dir_ + "/sift " + dir_ + "/b.png").code, 0);
  r = RunCli("match " + dir_ + "/feat/a.png.gdf " + dir_ + "/sift/b.png.gdf");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("sift"), std::string::npos) << r.output;
}

TEST_F(CliTest, BadInputsAreOneLineErrorsAndLeaveNothingBehind) {
  std::vector<std::string> before = Files();
  WriteFileAtomic(dir_ + "/fake.png", std::string("this is not an image"));
  std::vector<uint8_t> png = ReadFileBytes(dir_ + "/a.png");
  WriteFileAtomic(dir_ + "/truncated.png", png.data(), png.size() / 3);
  struct Case { std::string args, expect; };
  std::vector<Case> cases = {
      {"match --descriptor sift " + dir_ + "/missing.png " + dir_ + "/a.png --json " + dir_ + "/o.json", "missing.png"},
      {"match --descriptor sift " + dir_ + "/fake.png " + dir_ + "/a.png --json " + dir_ + "/o.json", "fake.png"},
      {"match --descriptor sift " + dir_ + "/truncated.png " + dir_ + "/a.png --viz " + dir_ + "/o.png", "truncated.png"},
      {"match --model " + dir_ + "/a.png " + dir_ + "/a.png " + dir_ + "/b.png --json " + dir_ + "/o.json", "a.png"},
      {"extract --descriptor sift --out " + dir_ + "/out --images " + dir_ + "/nothing", "nothing"},
      {"info " + dir_ + "/fake.png", "fake.png"},
  };
  for (const Case& c : cases) {
    RunResult r = RunCli(c.args);
    EXPECT_EQ(r.code, 1) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find("geodesc: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir_ + "/o.json"));
  EXPECT_FALSE(fs::exists(dir_ + "/o.png"));
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(CliTest, ZeroKeypointsAndUniformImagesGiveEmptyValidOutput) {
  cv::imwrite(dir_ + "/grey.png", cv::Mat(200, 200, CV_8U, cv::Scalar(128)));
  RunResult r = RunCli("extract --descriptor sift --out " + dir_ + "/e " + dir_ + "/grey.png");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(ReadFeatureFile(dir_ + "/e/grey.png.gdf").size(), 0u);
  r = RunCli("extract --model " + dir_ + "/random.gdm --max-keypoints 0 --out " + dir_ + "/z " + dir_ + "/a.png");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(ReadFeatureFile(dir_ + "/z/a.png.gdf").size(), 0u);
  r = RunCli("match --descriptor sift --json " + dir_ + "/g.json " + dir_ + "/grey.png " + dir_ + "/a.png");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(ReadFileText(dir_ + "/g.json"))["putative"], 0);
}

TEST_F(CliTest, InfoPrintsTheCard) {
  RunResult r = RunCli("info " + dir_ + "/random.gdm");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("l2net-v1"), std::string::npos);
  EXPECT_NE(r.output.find("\"steps\": 0"), std::string::npos) << r.output;
}

// colmap-export writes a database that COLMAP's own mapper reconstructs from.
TEST_F(CliTest, ColmapExportReconstructsASyntheticScene) {
  if (colmap::FindColmapOrEmpty().empty()) GTEST_SKIP() << "colmap is not installed";
  testing::SyntheticScene scene = testing::RenderRoomCorner();
  WriteSceneImages(scene, dir_ + "/scene");
  RunResult r = RunCli("colmap-export --descriptor sift --database " + dir_ + "/db.db --images " + dir_ +
                    "/scene --reconstruct " + dir_ + "/sparse");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("images registered"), std::string::npos) << r.output;
  colmap::Database db = colmap::Database::Open(dir_ + "/db.db", true);
  EXPECT_EQ(db.NumRows(colmap::DatabaseTable::kImages), static_cast<int64_t>(scene.views.size()));
  EXPECT_GT(db.NumVerifiedImagePairs(), 5);
  std::vector<std::string> models = colmap::ListSubModels(dir_ + "/sparse");
  ASSERT_FALSE(models.empty());
  // A second export does not overwrite the first without --overwrite.
  r = RunCli("colmap-export --descriptor sift --database " + dir_ + "/db.db --images " + dir_ + "/scene");
  EXPECT_EQ(r.code, 1);
}

}  // namespace
}  // namespace geodesc
