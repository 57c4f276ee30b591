#include "describe/dsp_sift.h"

#include <gtest/gtest.h>

#include <opencv2/features2d.hpp>

#include "describe/sift_descriptor.h"
#include "features/sift_detector.h"
#include "support/error_of.h"
#include "support/test_images.h"

namespace geodesc {
namespace {

Keypoints SomeKeypoints(const cv::Mat& img) {
  SiftDetectorOptions o;
  o.max_keypoints = 300;
  return DetectSiftKeypoints(img, o);
}

TEST(DspSift, ColmapScalesByDefault) {
  const std::vector<double> s = DspSiftOptions{}.Scales();
  ASSERT_EQ(s.size(), 10u);
  EXPECT_DOUBLE_EQ(s[0], 0.25);  // COLMAP: 1/6, which OpenCV 4.6's SIFT does not survive (dsp_sift.h)
  EXPECT_NEAR(s[1] - s[0], (3.0 - 0.25) / 10, 1e-12);
  EXPECT_LT(s.back(), 3.0);
}

TEST(DspSift, OneScaleOfOneIsRootSift) {
  const cv::Mat img = testing::TexturedImage(320, 240, 4);
  const Keypoints kps = SomeKeypoints(img);
  ASSERT_GT(kps.size(), 50u);
  DspSiftOptions one;
  one.min_scale = one.max_scale = 1;
  one.num_scales = 1;
  const cv::Mat dsp = ComputeDspSiftDescriptors(img, kps, one), root = ComputeSiftDescriptors(img, kps, true);
  ASSERT_EQ(dsp.rows, root.rows);
  EXPECT_LT(cv::norm(dsp, root, cv::NORM_INF), 1e-5);
}

TEST(DspSift, UnitNonNegativeRowsThatDifferFromRootSift) {
  const cv::Mat img = testing::TexturedImage(320, 240, 6);
  const Keypoints kps = SomeKeypoints(img);
  const cv::Mat dsp = ComputeDspSiftDescriptors(img, kps), root = ComputeSiftDescriptors(img, kps, true);
  ASSERT_EQ(dsp.rows, static_cast<int>(kps.size()));
  double mean_dot = 0;
  for (int i = 0; i < dsp.rows; ++i) {
    EXPECT_NEAR(cv::norm(dsp.row(i)), 1.0, 1e-4);
    double lo;
    cv::minMaxLoc(dsp.row(i), &lo);
    EXPECT_GE(lo, 0.0);
    mean_dot += dsp.row(i).dot(root.row(i)) / dsp.rows;
  }
  // Related to the one-size descriptor but not the same.
  EXPECT_GT(mean_dot, 0.6);
  EXPECT_LT(mean_dot, 0.99);
}

// The point of pooling: a keypoint whose detected scale is off by 30 % keeps
// a closer descriptor than RootSIFT's.
TEST(DspSift, LessSensitiveToScaleErrorsThanRootSift) {
  const cv::Mat img = testing::TexturedImage(400, 300, 8);
  const Keypoints kps = SomeKeypoints(img);
  Keypoints off = kps;
  for (Keypoint& k : off) {
    k.scale *= 1.3f;
    k.octave = 0;  // let ToCvKeyPoint pick the level of the new scale
  }
  Keypoints same = kps;
  for (Keypoint& k : same) k.octave = 0;
  auto mean_distance = [](const cv::Mat& a, const cv::Mat& b) {
    double d = 0;
    for (int i = 0; i < a.rows; ++i) d += cv::norm(a.row(i), b.row(i)) / a.rows;
    return d;
  };
  const double dsp = mean_distance(ComputeDspSiftDescriptors(img, same), ComputeDspSiftDescriptors(img, off));
  const double root = mean_distance(ComputeSiftDescriptors(img, same, true), ComputeSiftDescriptors(img, off, true));
  EXPECT_LT(dsp, 0.8 * root) << "DSP-SIFT " << dsp << ", RootSIFT " << root;
}

// OpenCV 4.6 overflows a heap buffer for SIFT windows under about 1 px on their
// level (dsp_sift.cc): COLMAP's smallest factor, 1/6, on small keypoints is
// such a window. Widened, every row is a unit descriptor (and glibc's malloc,
// ASan and valgrind see no overflow: this test aborted before the fix).
TEST(DspSift, TinyWindowsDoNotOverflow) {
  const cv::Mat img = testing::TexturedImage(200, 160, 9);
  Keypoints kps = SomeKeypoints(img);
  ASSERT_GT(kps.size(), 20u);
  for (Keypoint& k : kps) {
    k.scale = 0.7f;
    k.octave = 0;  // level chosen from the scale: the finest ones
  }
  DspSiftOptions colmap;
  colmap.min_scale = 1.0 / 6;
  for (int round = 0; round < 3; ++round) {
    const cv::Mat d = ComputeDspSiftDescriptors(img, kps, colmap);
    ASSERT_EQ(d.rows, static_cast<int>(kps.size()));
    for (int i = 0; i < d.rows; ++i) ASSERT_NEAR(cv::norm(d.row(i)), 1.0, 1e-4) << "row " << i;
  }
}

TEST(DspSift, PatchVersionIsPooledSiftAtTheCentre) {
  const cv::Mat patch = testing::TexturedImage(65, 65, 2);
  const float size = 65 / 5.303f;
  // One window factor of 1: OpenCV's SIFT at the centre, RootSIFT-normalised.
  std::vector<cv::KeyPoint> kp{cv::KeyPoint(32, 32, size, 0, 0, 0)};
  cv::Mat raw, ref(1, 128, CV_32F, cv::Scalar(0));
  cv::SIFT::create()->compute(patch, kp, raw);
  ASSERT_EQ(raw.rows, 1);
  NormalizeSiftRow(raw, true, ref);
  DspSiftOptions one;
  one.min_scale = one.max_scale = 1;
  one.num_scales = 1;
  cv::Mat a(1, 128, CV_32F), b(1, 128, CV_32F);
  DspSiftOfPatch(patch, size, one, a);
  EXPECT_LT(cv::norm(a, ref, cv::NORM_INF), 1e-5);
  DspSiftOfPatch(patch, size, DspSiftOptions{}, b);
  EXPECT_NEAR(cv::norm(b), 1.0, 1e-4);
  EXPECT_GT(cv::norm(a, b), 0.05);
}

TEST(DspSift, BadOptionsAreClearErrors) {
  DspSiftOptions o;
  o.num_scales = 0;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("number of scales"), std::string::npos);
  o = {};
  o.min_scale = 4;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("0 < min <= max"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([] { ComputeDspSiftDescriptors(cv::Mat(), {}); }).find("8-bit"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
