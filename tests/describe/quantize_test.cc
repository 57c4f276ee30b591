#include "describe/quantize.h"

#include <gtest/gtest.h>

#include "describe/sift_descriptor.h"
#include "features/feature_set.h"
#include "features/sift_detector.h"
#include "support/test_images.h"

namespace geodesc {
namespace {

TEST(Quantize, MapsAndSaturates) {
  cv::Mat f = (cv::Mat_<float>(1, 6) << -1.0f, -0.5f, 0.0f, 0.5f, 0.999f, 1.0f);
  cv::Mat q = QuantizeDescriptors(f);
  EXPECT_EQ(q.at<uint8_t>(0), 0);
  EXPECT_EQ(q.at<uint8_t>(1), 64);
  EXPECT_EQ(q.at<uint8_t>(2), 128);
  EXPECT_EQ(q.at<uint8_t>(3), 192);
  EXPECT_EQ(q.at<uint8_t>(4), 255);
  EXPECT_EQ(q.at<uint8_t>(5), 255);  // 1.0 * 128 + 128 = 256 would wrap to 0
}

TEST(Quantize, DequantisedDescriptorsStayClose) {
  cv::Mat f(50, 128, CV_32F);
  cv::randn(f, 0, 1);
  for (int i = 0; i < f.rows; ++i) f.row(i) /= cv::norm(f.row(i));
  FeatureSet s;
  s.descriptors = QuantizeDescriptors(f);
  cv::Mat back = FloatDescriptors(s);
  for (int i = 0; i < f.rows; ++i) EXPECT_GT(f.row(i).dot(back.row(i)), 0.999);
}

TEST(SiftBaselines, UnitNormAndRootSiftIsSqrtOfL1) {
  cv::Mat img = testing::TexturedImage(320, 240, 9);
  SiftDetectorOptions o;
  o.max_keypoints = 200;
  Keypoints kps = DetectSiftKeypoints(img, o);
  ASSERT_GT(kps.size(), 50u);
  cv::Mat sift = ComputeSiftDescriptors(img, kps, false), root = ComputeSiftDescriptors(img, kps, true);
  ASSERT_EQ(sift.rows, static_cast<int>(kps.size()));
  for (int i = 0; i < sift.rows; ++i) {
    EXPECT_NEAR(cv::norm(sift.row(i)), 1.0, 1e-4);
    EXPECT_NEAR(cv::norm(root.row(i)), 1.0, 1e-4);
    // root = sqrt(sift / |sift|_1), element-wise.
    double l1 = cv::norm(sift.row(i), cv::NORM_L1);
    for (int j = 0; j < 128; j += 17) EXPECT_NEAR(root.at<float>(i, j), std::sqrt(sift.at<float>(i, j) / l1), 1e-4);
  }
}

}  // namespace
}  // namespace geodesc
