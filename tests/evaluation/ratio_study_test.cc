#include "evaluation/ratio_study.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "evaluation/epipolar_ground_truth.h"

namespace geodesc {
namespace {

TEST(RatioStudy, PrecisionCurveByHand) {
  // Ratios 0.3 (correct), 0.6 (correct), 0.7 (wrong), 0.9 (wrong), 1.0 (correct).
  std::vector<RatioSample> s = {{0.9f, false}, {0.3f, true}, {1.0f, true}, {0.6f, true}, {0.7f, false}};
  auto curve = PrecisionCurve(s, {0.2, 0.5, 0.65, 0.8, 1.0});
  ASSERT_EQ(curve.size(), 5u);
  EXPECT_EQ(curve[0].putative, 0u);
  EXPECT_DOUBLE_EQ(curve[0].precision, 1.0);  // nothing accepted: vacuously precise
  EXPECT_EQ(curve[1].putative, 1u);
  EXPECT_DOUBLE_EQ(curve[2].precision, 1.0);
  EXPECT_DOUBLE_EQ(curve[3].precision, 2.0 / 3.0);
  EXPECT_EQ(curve[4].putative, 5u);
  EXPECT_DOUBLE_EQ(curve[4].precision, 3.0 / 5.0);
  // Precision 0.8 lies between 0.65 (1.0) and 0.8 (2/3): interpolated at 0.65 + 0.15 * 0.2 / (1/3).
  EXPECT_NEAR(RatioForPrecision(curve, 0.8), 0.65 + 0.15 * 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(RatioForPrecision(curve, 0.1), 1.0);  // never that low: the curve's end
}

TEST(RatioStudy, SamplesComeFromNearestNeighbours) {
  FeatureSet a, b;
  a.descriptors = (cv::Mat_<float>(2, 2) << 1, 0, 0, 1);
  b.descriptors = (cv::Mat_<float>(3, 2) << 0.8f, 0.6f, 0, 1, -1, 0);
  a.keypoints.resize(2);
  b.keypoints.resize(3);
  std::vector<std::pair<size_t, size_t>> asked;
  auto judge = [&](size_t i, size_t j) {
    asked.push_back({i, j});
    return i == 0 ? 1 : -1;  // the second keypoint has no ground truth
  };
  auto s = CollectRatioSamples(a, b, judge);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(asked[0], std::make_pair(size_t{0}, size_t{0}));
  EXPECT_EQ(asked[1], std::make_pair(size_t{1}, size_t{1}));
  // a0 = (1,0): d1 = |(0.2,-0.6)| = sqrt(0.4), d2 = |(1,-1)| = sqrt(2).
  EXPECT_NEAR(s[0].ratio, std::sqrt(0.4 / 2.0), 1e-6);
  EXPECT_TRUE(s[0].correct);
}

TEST(EpipolarGroundTruth, TrueCorrespondencesLieOnTheLines) {
  GroundTruthCamera a, b;
  a.K << 800, 0, 320, 0, 810, 240, 0, 0, 1;
  b.K = a.K;
  a.center = Eigen::Vector3d(0, 0, 0);
  b.center = Eigen::Vector3d(1, 0.2, 0.1);
  b.R_world_to_camera = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d F = FundamentalFromCameras(a, b);
  auto project = [](const GroundTruthCamera& c, const Eigen::Vector3d& X) {
    Eigen::Vector3d p = c.K * (c.R_world_to_camera * (X - c.center));
    return Eigen::Vector2d(p.x() / p.z(), p.y() / p.z());
  };
  for (const Eigen::Vector3d& X : {Eigen::Vector3d(0.3, -0.2, 5), Eigen::Vector3d(-1, 0.5, 8)}) {
    const Eigen::Vector2d xa = project(a, X), xb = project(b, X);
    EXPECT_LT(SymmetricEpipolarDistance(F, xa, xb), 1e-6);
    // Moving xb off its line by 5 px perpendicular to it gives 5 px in image b.
    Eigen::Vector3d line = F * Eigen::Vector3d(xa.x(), xa.y(), 1);
    Eigen::Vector2d n = Eigen::Vector2d(line.x(), line.y()).normalized();
    EXPECT_GE(SymmetricEpipolarDistance(F, xa, xb + 5 * n), 5.0 - 1e-6);
  }
}

}  // namespace
}  // namespace geodesc
