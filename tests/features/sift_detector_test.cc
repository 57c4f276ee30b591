#include "features/sift_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <tuple>

#include "support/test_images.h"

namespace geodesc {
namespace {

TEST(SiftDetector, BudgetKeepsLargestAndRemovesDuplicates) {
  cv::Mat img = testing::TexturedImage(640, 480, 11);
  SiftDetectorOptions all;
  all.max_keypoints = -1;
  Keypoints every = DetectSiftKeypoints(img, all);
  ASSERT_GT(every.size(), 1000u);
  SiftDetectorOptions budget;
  budget.max_keypoints = 500;
  Keypoints some = DetectSiftKeypoints(img, budget);
  ASSERT_EQ(some.size(), 500u);
  for (size_t i = 1; i < some.size(); ++i) EXPECT_GE(some[i - 1].scale, some[i].scale);
  EXPECT_GE(some.back().scale, every[500].scale);  // nothing smaller was kept over a larger one
  std::set<std::tuple<float, float, float, float>> seen;
  for (const Keypoint& k : every) EXPECT_TRUE(seen.insert({k.x, k.y, k.scale, k.orientation}).second);
}

TEST(SiftDetector, UprightHasZeroOrientationAndNoDuplicatePositions) {
  cv::Mat img = testing::TexturedImage(400, 300, 5);
  SiftDetectorOptions o;
  o.upright = true;
  o.max_keypoints = -1;
  Keypoints kps = DetectSiftKeypoints(img, o);
  ASSERT_FALSE(kps.empty());
  std::set<std::tuple<float, float, float>> seen;
  for (const Keypoint& k : kps) {
    EXPECT_EQ(k.orientation, 0.0f);
    EXPECT_TRUE(seen.insert({k.x, k.y, k.scale}).second);
  }
}

TEST(SiftDetector, ZeroBudgetAndUniformImageGiveNothing) {
  SiftDetectorOptions o;
  o.max_keypoints = 0;
  EXPECT_TRUE(DetectSiftKeypoints(testing::TexturedImage(200, 200, 1), o).empty());
  EXPECT_TRUE(DetectSiftKeypoints(cv::Mat(200, 200, CV_8U, cv::Scalar(128)), SiftDetectorOptions{}).empty());
}

// Share of `wanted` with a keypoint of `have` at the same place and scale (within
// the tolerances, relative to the scale).
double FoundShare(const Keypoints& wanted, const Keypoints& have, float place, float scale) {
  if (wanted.empty()) return 0;
  size_t found = 0;
  for (const Keypoint& a : wanted) {
    for (const Keypoint& b : have) {
      if (std::abs(a.x - b.x) <= place * a.scale && std::abs(a.y - b.y) <= place * a.scale &&
          std::abs(b.scale / a.scale - 1) <= scale) {
        ++found;
        break;
      }
    }
  }
  return static_cast<double>(found) / wanted.size();
}

// Tiles of 128 pixels on a 640x480 image (downscale factor 4: scales below 6.4
// from the tiles, above from the quarter-size image) against one detection of
// the whole image.
TEST(SiftDetector, TiledDetectionFindsTheWholeImageKeypoints) {
  cv::Mat img = testing::TexturedImage(640, 480, 11);
  SiftDetectorOptions whole;
  whole.max_keypoints = -1;
  SiftDetectorOptions tiled = whole;
  tiled.tile_size = 128;
  tiled.tile_above_megapixels = 0.1;
  Keypoints a = DetectSiftKeypoints(img, whole), b = DetectSiftKeypoints(img, tiled);
  Keypoints a_small, a_large, b_small, b_large;
  for (const Keypoint& k : a) (k.scale < 6.4f ? a_small : a_large).push_back(k);
  for (const Keypoint& k : b) (k.scale < 6.4f ? b_small : b_large).push_back(k);
  ASSERT_GT(a_small.size(), 500u);
  ASSERT_GT(a_large.size(), 20u);
  const double small_found = FoundShare(a_small, b_small, 0.01f, 1e-3f);
  const double small_extra = 1 - FoundShare(b_small, a_small, 0.01f, 1e-3f);
  const double large_found = FoundShare(a_large, b_large, 0.5f, 0.2f);
  std::printf("whole %zu + %zu, tiled %zu + %zu; small found %.3f, small extra %.3f, large found %.3f\n", a_small.size(),
              a_large.size(), b_small.size(), b_large.size(), small_found, small_extra, large_found);
  EXPECT_GT(small_found, 0.97);
  EXPECT_LT(small_extra, 0.03);
  EXPECT_GT(large_found, 0.5);
  EXPECT_NEAR(static_cast<double>(b_large.size()) / a_large.size(), 1.0, 0.5);
  for (const Keypoint& k : b) {
    EXPECT_TRUE(k.x >= -0.5f && k.y >= -0.5f && k.x <= 639.5f && k.y <= 479.5f);
    EXPECT_EQ(k.octave, k.scale < 6.4f ? k.octave : SiftOctave(k.scale));
  }
  // Below the threshold the image is detected whole.
  tiled.tile_above_megapixels = 1.0;
  EXPECT_EQ(DetectSiftKeypoints(img, tiled).size(), a.size());
}

TEST(SiftDetector, CvKeyPointRoundTrip) {
  Keypoint k{10.5f, 20.25f, 3.2f, 1.0f, 0.5f, 0};
  cv::KeyPoint c = ToCvKeyPoint(k);
  EXPECT_FLOAT_EQ(c.size, 6.4f);
  EXPECT_NEAR(c.angle, 57.29578f, 1e-3);
  Keypoint back = FromCvKeyPoint(c);
  EXPECT_FLOAT_EQ(back.x, k.x);
  EXPECT_FLOAT_EQ(back.scale, k.scale);
  EXPECT_NEAR(back.orientation, k.orientation, 1e-6);
  // Derived octave: sigma 3.2 = 1.6 * 2^1 -> octave 1, layer 0.
  int oct = SiftOctave(3.2f);
  EXPECT_EQ(static_cast<int8_t>(oct & 255), 1);
  EXPECT_EQ((oct >> 8) & 255, 0);
  EXPECT_EQ(static_cast<int8_t>(SiftOctave(0.9f) & 255), -1);
}

}  // namespace
}  // namespace geodesc
