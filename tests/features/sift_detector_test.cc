#include "features/sift_detector.h"

#include <gtest/gtest.h>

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
