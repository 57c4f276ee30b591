#include "evaluation/synthetic_pairs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "matching/homography_io.h"
#include "support/error_of.h"
#include "support/test_images.h"

namespace geodesc {
namespace {

TEST(SyntheticPairs, SameSeedSamePairOtherSeedOtherWarp) {
  const cv::Mat img = testing::TexturedImage(200, 150, 3);
  SyntheticWarpOptions o;
  SyntheticPair p = MakeSyntheticPair(img, o, 7), q = MakeSyntheticPair(img, o, 7), r = MakeSyntheticPair(img, o, 8);
  EXPECT_EQ(cv::norm(p.H, q.H, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(p.b, q.b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(p.H, r.H, cv::NORM_INF), 1e-6);
  EXPECT_EQ(p.a.size(), p.b.size());
  EXPECT_EQ(p.b.type(), CV_8UC1);
}

TEST(SyntheticPairs, TheHomographyMapsTheImageOntoItsWarp) {
  const cv::Mat img = testing::TexturedImage(240, 180, 5);
  SyntheticWarpOptions o;
  o.max_gain = 0;
  o.max_offset = 0;
  o.noise_sigma = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    SyntheticPair p = MakeSyntheticPair(img, o, seed);
    double err = 0;
    int n = 0;
    for (int y = 10; y < img.rows - 10; y += 7) {
      for (int x = 10; x < img.cols - 10; x += 7) {
        const cv::Point2d q = ApplyHomography(p.H, x, y);
        if (q.x < 2 || q.y < 2 || q.x > img.cols - 3 || q.y > img.rows - 3) continue;
        cv::Mat v;
        cv::getRectSubPix(p.b, cv::Size(1, 1), cv::Point2f(static_cast<float>(q.x), static_cast<float>(q.y)), v, CV_32F);
        err += std::abs(v.at<float>(0) - img.at<uint8_t>(y, x));
        ++n;
      }
    }
    ASSERT_GT(n, 100) << "seed " << seed;
    // Bilinear resampling of a smooth texture: a few grey levels on average;
    // a wrong or inverted H gives tens.
    EXPECT_LT(err / n, 6.0) << "seed " << seed;
  }
}

TEST(SyntheticPairs, WarpsStayWithinTheirLimits) {
  SyntheticWarpOptions o;
  o.max_rotation_deg = 10;
  o.max_scale_log2 = 0.25;
  o.max_corner_shift = 0;
  std::mt19937_64 rng(1);
  for (int k = 0; k < 50; ++k) {
    const cv::Mat H = RandomHomography(cv::Size(101, 101), o, &rng);
    // A similarity about the centre: the centre stays, angles and scales bounded.
    const cv::Point2d c = ApplyHomography(H, 50, 50), e = ApplyHomography(H, 60, 50);
    EXPECT_NEAR(c.x, 50, 1e-4);  // float corners in getPerspectiveTransform
    EXPECT_NEAR(c.y, 50, 1e-4);
    const double angle = std::atan2(e.y - c.y, e.x - c.x) * 180 / CV_PI, scale = std::hypot(e.x - c.x, e.y - c.y) / 10;
    EXPECT_LE(std::abs(angle), 10 + 1e-3);
    EXPECT_LE(std::abs(std::log2(scale)), 0.25 + 1e-4);
  }
}

TEST(SyntheticPairs, BadInputIsAClearError) {
  SyntheticWarpOptions o;
  o.max_corner_shift = 0.3;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("corner shift"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([] { MakeSyntheticPair(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), {}, 1); }).find("32 x 32"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([] { MakeSyntheticPair(cv::Mat(40, 40, CV_32F, cv::Scalar(0)), {}, 1); }).find("8-bit"),
            std::string::npos);
}

TEST(SyntheticPairs, LimitImageSideKeepsTheAspect) {
  const cv::Mat img(300, 1200, CV_8UC1, cv::Scalar(9));
  const cv::Mat small = LimitImageSide(img, 600);
  EXPECT_EQ(small.cols, 600);
  EXPECT_EQ(small.rows, 150);
  EXPECT_EQ(LimitImageSide(img, 2000).data, img.data);
  EXPECT_EQ(LimitImageSide(img, 0).data, img.data);
}

}  // namespace
}  // namespace geodesc
