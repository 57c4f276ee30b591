// View synthesis through the CLI: match --view-synthesis on a strong
// synthetic tilt (more correct matches than the plain match, a homography
// close to the truth); feature files are refused. extract and colmap-export
// --view-synthesis: one feature set per image with the views' keypoints added.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/run_cli.h"
#include "support/test_images.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;
using testing::RunCli;

nlohmann::json ReadViewTestJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class ViewSynthesisCliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("views"); }
  void TearDown() override { fs::remove_all(dir_); }
  // a.png and b.png in `images`, b a tilt of 3.5 at 40 degrees of a (plain
  // matching fails there), and the homography a -> b in dir_/H.xml.
  void WriteTiltedPair(const std::string& images) const {
    const cv::Mat a = testing::TexturedImage(360, 360, 50);
    const double t = 3.5, r = 40 * CV_PI / 180;
    const cv::Matx33d H = cv::Matx33d(1, 0, 180, 0, 1, 180, 0, 0, 1) * cv::Matx33d(1 / t, 0, 0, 0, 1, 0, 0, 0, 1) *
                          cv::Matx33d(std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r), 0, 0, 0, 1) *
                          cv::Matx33d(1, 0, -180, 0, 1, -180, 0, 0, 1);
    cv::Mat b;
    cv::warpPerspective(a, b, cv::Mat(H), a.size(), cv::INTER_AREA, cv::BORDER_CONSTANT, cv::Scalar(128));
    cv::imwrite(images + "/a.png", a);
    cv::imwrite(images + "/b.png", b);
    cv::FileStorage fsw(dir_ + "/H.xml", cv::FileStorage::WRITE);
    fsw << "H" << cv::Mat(H);
    fsw.release();
  }
  std::string dir_;
};

TEST_F(ViewSynthesisCliTest, MatchWithViewSynthesisOnAStrongTilt) {
  WriteTiltedPair(dir_);
  const std::string common = dir_ + "/a.png " + dir_ + "/b.png --descriptor sift --max-keypoints 1500 --geometry "
                             "homography --gt-homography " + dir_ + "/H.xml";
  testing::RunResult plain = RunCli("match " + common + " --json " + dir_ + "/p.json");
  ASSERT_EQ(plain.code, 0) << plain.output;
  testing::RunResult views =
      RunCli("match " + common + " --view-synthesis --vs-min-inliers 0 --vs-keypoints 800 --json " + dir_ + "/v.json");
  ASSERT_EQ(views.code, 0) << views.output;
  const nlohmann::json p = ReadViewTestJson(dir_ + "/p.json"), v = ReadViewTestJson(dir_ + "/v.json");
  EXPECT_TRUE(v["view_synthesis"]["synthesised"].get<bool>());
  EXPECT_EQ(v["view_synthesis"]["views_a"], 18);
  EXPECT_GT(v["correct"].get<int>(), 2 * p["correct"].get<int>() + 20) << p["correct"] << " vs " << v["correct"];
  ASSERT_TRUE(v.contains("corner_error_px"));
  EXPECT_LT(v["corner_error_px"].get<double>(), 5.0);
  // Feature files cannot be re-viewed.
  testing::RunResult bad = RunCli("extract --descriptor sift --out " + dir_ + "/f " + dir_ + "/a.png");
  ASSERT_EQ(bad.code, 0) << bad.output;
  bad = RunCli("match " + dir_ + "/f/a.png.gdf " + dir_ + "/f/a.png.gdf --view-synthesis");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.output.find("--view-synthesis needs the images"), std::string::npos) << bad.output;
}

TEST_F(ViewSynthesisCliTest, ExtractAndColmapExportAddTheViews) {
  fs::create_directories(dir_ + "/img");
  WriteTiltedPair(dir_ + "/img");
  const std::string images = dir_ + "/img/a.png " + dir_ + "/img/b.png";
  int correct[2] = {0, 0};
  for (int views = 0; views < 2; ++views) {
    const std::string out = dir_ + (views ? "/v" : "/p");
    testing::RunResult e = RunCli("extract --descriptor sift --max-keypoints 1500 --out " + out + " " + images +
                                  (views ? " --view-synthesis --vs-keypoints 800" : ""));
    ASSERT_EQ(e.code, 0) << e.output;
    testing::RunResult m = RunCli("match " + out + "/a.png.gdf " + out + "/b.png.gdf --geometry homography "
                                  "--gt-homography " + dir_ + "/H.xml --json " + out + ".json");
    ASSERT_EQ(m.code, 0) << m.output;
    correct[views] = ReadViewTestJson(out + ".json")["correct"].get<int>();
  }
  EXPECT_GT(correct[1], 2 * correct[0] + 20) << correct[0] << " vs " << correct[1];
  // colmap-export: the database's images carry the added keypoints too.
  size_t keypoints[2] = {0, 0};
  for (int views = 0; views < 2; ++views) {
    testing::RunResult c = RunCli("colmap-export --descriptor sift --max-keypoints 1500 --images " + dir_ +
                                  "/img --database " + dir_ + "/db" + std::to_string(views) + ".db" +
                                  (views ? " --view-synthesis --vs-keypoints 800" : ""));
    ASSERT_EQ(c.code, 0) << c.output;
    const size_t at = c.output.find(" images, ");
    ASSERT_NE(at, std::string::npos) << c.output;
    keypoints[views] = std::stoul(c.output.substr(at + 9));
  }
  EXPECT_GT(keypoints[1], keypoints[0] + 200);
  testing::RunResult bad = RunCli("extract --descriptor sift --out " + dir_ + "/x " + images + " --view-synthesis "
                                  "--vs-keypoints 4");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("--vs-keypoints"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace geodesc
