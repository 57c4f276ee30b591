// Geometric verification: inliers of a generated two-view scene, and the
// accuracy of the fundamental matrix, which guided matching's band relies on.
#include "matching/geometric_verification.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "evaluation/epipolar_ground_truth.h"
#include "util/error.h"

namespace geodesc {
namespace {

struct TwoViewScene {
  GroundTruthCamera a, b;
  Keypoints ka, kb;
  std::vector<Match> matches;
  std::vector<bool> is_true;
  std::vector<Eigen::Vector2d> exact_a, exact_b;  // noise-free projections of the true matches
};

// 400 points in front of two cameras 1 m apart (turned 10 degrees), seen with
// 0.7 px noise; 30 % of the matches pair a point with a random other one.
TwoViewScene MakeTwoViewScene() {
  TwoViewScene s;
  s.a.K << 1000, 0, 640, 0, 1000, 480, 0, 0, 1;
  s.b.K = s.a.K;
  s.b.R_world_to_camera = Eigen::AngleAxisd(0.17, Eigen::Vector3d::UnitY()).toRotationMatrix();
  s.b.center = Eigen::Vector3d(1, 0.1, 0);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> x(-4, 4), z(5, 15), u(0, 1);
  std::normal_distribution<double> noise(0, 0.7);
  auto project = [](const GroundTruthCamera& c, const Eigen::Vector3d& X) {
    return Eigen::Vector2d((c.K * (c.R_world_to_camera * (X - c.center))).hnormalized());
  };
  std::vector<Eigen::Vector2d> pb_all;
  for (uint32_t i = 0; s.ka.size() < 400; ++i) {
    const Eigen::Vector3d X(x(rng), 0.7 * x(rng), z(rng));
    const Eigen::Vector2d pa = project(s.a, X), pb = project(s.b, X);
    if (pa.x() < 0 || pa.x() > 1280 || pa.y() < 0 || pa.y() > 960 || pb.x() < 0 || pb.x() > 1280 || pb.y() < 0 ||
        pb.y() > 960)
      continue;
    Keypoint ka, kb;
    ka.x = static_cast<float>(pa.x() + noise(rng));
    ka.y = static_cast<float>(pa.y() + noise(rng));
    kb.x = static_cast<float>(pb.x() + noise(rng));
    kb.y = static_cast<float>(pb.y() + noise(rng));
    s.ka.push_back(ka);
    s.kb.push_back(kb);
    s.exact_a.push_back(pa);
    s.exact_b.push_back(pb);
  }
  std::uniform_int_distribution<uint32_t> other(0, 399);
  for (uint32_t i = 0; i < 400; ++i) {
    const bool outlier = u(rng) < 0.3;
    s.matches.push_back({i, outlier ? other(rng) : i, 0});
    s.is_true.push_back(s.matches.back().b == i);
  }
  return s;
}

// The 95th percentile over the true correspondences of their distance to the
// estimated F's epipolar lines (noise-free positions: the F's own error).
double F95(const TwoViewScene& s, const cv::Mat& F) {
  Eigen::Matrix3d f;
  cv::cv2eigen(F, f);
  std::vector<double> d;
  for (size_t i = 0; i < s.exact_a.size(); ++i) d.push_back(SymmetricEpipolarDistance(f, s.exact_a[i], s.exact_b[i]));
  std::sort(d.begin(), d.end());
  return d[d.size() * 95 / 100];
}

TEST(GeometricVerification, FindsTheInliersWithEitherMethod) {
  const TwoViewScene s = MakeTwoViewScene();
  for (RansacMethod method : {RansacMethod::kRansac, RansacMethod::kUsacAccurate}) {
    VerificationOptions o;
    o.method = method;
    const VerificationResult r = VerifyMatches(s.ka, s.kb, s.matches, o);
    ASSERT_FALSE(r.model.empty());
    size_t true_kept = 0, wrong_kept = 0, true_count = 0;
    for (size_t i = 0; i < s.matches.size(); ++i) {
      true_count += s.is_true[i];
      true_kept += s.is_true[i] && r.inlier[i];
      wrong_kept += !s.is_true[i] && r.inlier[i];
    }
    EXPECT_GE(true_kept, true_count * 95 / 100);
    EXPECT_LE(wrong_kept, 10u);  // a random match near its epipolar line passes
  }
}

TEST(GeometricVerification, UsacGivesTheMoreAccurateFundamentalMatrix) {
  const TwoViewScene s = MakeTwoViewScene();
  VerificationOptions o;
  const double ransac = F95(s, VerifyMatches(s.ka, s.kb, s.matches, o).model);
  o.method = RansacMethod::kUsacAccurate;
  const double usac = F95(s, VerifyMatches(s.ka, s.kb, s.matches, o).model);
  EXPECT_LT(usac, 1.5);
  EXPECT_LT(usac, ransac);
  RecordProperty("ransac_f95_px", std::to_string(ransac));
  RecordProperty("usac_f95_px", std::to_string(usac));
}

TEST(GeometricVerification, TooFewMatchesAndBadOptions) {
  const TwoViewScene s = MakeTwoViewScene();
  const std::vector<Match> seven(s.matches.begin(), s.matches.begin() + 7);
  const VerificationResult r = VerifyMatches(s.ka, s.kb, seven, VerificationOptions{});
  EXPECT_TRUE(r.model.empty());
  EXPECT_EQ(r.num_inliers, 0u);
  VerificationOptions o;
  o.threshold_px = 0;
  EXPECT_THROW(o.Check(), Error);
  EXPECT_THROW(ParseGeometryModel("affine"), Error);
}

}  // namespace
}  // namespace geodesc
