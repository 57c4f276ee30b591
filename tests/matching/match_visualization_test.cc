#include "matching/match_visualization.h"

#include <gtest/gtest.h>

#include <set>

#include "util/error.h"

namespace geodesc {
namespace {

// `n` matches whose first keypoints lie on a 100 x 100 grid over a 400 x 400
// image, all but the first `crowd` of them in the top-left cell's corner.
struct Scene {
  Keypoints a, b;
  std::vector<Match> matches;
  std::vector<size_t> all;
};

Scene MakeScene(int n, int crowd) {
  Scene s;
  for (int i = 0; i < n; ++i) {
    Keypoint k;
    k.x = i < crowd ? static_cast<float>(i % 10) : static_cast<float>((i * 37) % 400);
    k.y = i < crowd ? static_cast<float>(i / 10 % 10) : static_cast<float>((i * 91) % 400);
    s.a.push_back(k);
    s.b.push_back(k);
    s.matches.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(i), static_cast<float>(n - i)});
    s.all.push_back(i);
  }
  return s;
}

TEST(SpreadMatchSubset, TakesOnePerCellBeforeASecond) {
  const Scene s = MakeScene(1000, 900);  // 900 crowded in one corner, 100 spread
  const std::vector<size_t> subset = SpreadMatchSubset(s.a, s.matches, s.all, 50, cv::Size(400, 400));
  ASSERT_EQ(subset.size(), 50u);
  EXPECT_EQ(std::set<size_t>(subset.begin(), subset.end()).size(), 50u);
  size_t crowded = 0;
  for (size_t i : subset) crowded += i < 900;
  EXPECT_LE(crowded, 2u);  // the corner is one or two cells of about 50
}

TEST(SpreadMatchSubset, KeepsAllWhenFewerThanAsked) {
  const Scene s = MakeScene(20, 0);
  EXPECT_EQ(SpreadMatchSubset(s.a, s.matches, s.all, 50, cv::Size(400, 400)), s.all);
}

TEST(DrawMatches, KeepsColourAndPutsOutliersBelowInAllMode) {
  cv::Mat colour(400, 400, CV_8UC3, cv::Scalar(200, 10, 10)), gray(400, 400, CV_8UC1, cv::Scalar(90));
  const Scene s = MakeScene(40, 0);
  std::vector<bool> inlier(40, true);
  inlier[3] = false;
  MatchDrawingOptions options;
  const cv::Mat subset = DrawMatches(colour, s.a, gray, s.b, {}, {}, options);
  const int banner = subset.rows - 400;
  ASSERT_GT(banner, 0);
  EXPECT_EQ(subset.cols, 800);
  EXPECT_EQ(subset.at<cv::Vec3b>(banner + 5, 5), cv::Vec3b(200, 10, 10));
  EXPECT_EQ(subset.at<cv::Vec3b>(banner + 5, 405), cv::Vec3b(90, 90, 90));
  options.all_matches = true;
  const cv::Mat all = DrawMatches(colour, s.a, gray, s.b, s.matches, inlier, options);
  EXPECT_EQ(all.rows, 2 * subset.rows);
  // The one outlier (a horizontal line at its keypoints' row), magenta on the
  // lower pair only.
  const int row = banner + cvRound(s.a[3].y);
  const cv::Vec3b lower = all.at<cv::Vec3b>(subset.rows + row, 300), upper = all.at<cv::Vec3b>(row, 300);
  EXPECT_GT(lower[2], 150);
  EXPECT_LT(lower[1], 100);
  EXPECT_EQ(upper, cv::Vec3b(200, 10, 10));
}

TEST(DrawMatches, RejectsOutOfRangeMatches) {
  cv::Mat image(50, 50, CV_8UC1, cv::Scalar(0));
  const Scene s = MakeScene(5, 0);
  std::vector<Match> bad = {{0, 9, 1.0f}};
  EXPECT_THROW(DrawMatches(image, s.a, image, s.b, bad, {true}, MatchDrawingOptions{}), Error);
}

}  // namespace
}  // namespace geodesc
