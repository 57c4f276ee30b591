#include "sfm/similarity.h"

#include <gtest/gtest.h>

#include <cmath>

#include "util/error.h"

namespace geodesc {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A camera centre at distance `d` from the origin, `deg` degrees from the z
// axis towards +x.
Eigen::Vector3d AtAngle(double deg, double d = 10.0) {
  return d * Eigen::Vector3d(std::sin(deg * kDeg), 0.0, std::cos(deg * kDeg));
}

TEST(Similarity, AngleGaussian) {
  EXPECT_DOUBLE_EQ(AngleGaussian(0, 15), 1.0);
  EXPECT_DOUBLE_EQ(AngleGaussian(15, 15), std::exp(-0.5));
  EXPECT_DOUBLE_EQ(AngleGaussian(-15, 15), std::exp(-0.5));
  EXPECT_DOUBLE_EQ(AngleGaussian(30, 20), std::exp(-900.0 / 800.0));
  EXPECT_THROW(AngleGaussian(1, 0), Error);
  EXPECT_THROW(AngleGaussian(1, -2), Error);
}

TEST(Similarity, AngleBetween) {
  EXPECT_NEAR(AngleBetweenDeg({1, 0, 0}, {0, 1, 0}), 90, 1e-12);
  EXPECT_NEAR(AngleBetweenDeg({1, 0, 0}, {-3, 0, 0}), 180, 1e-12);
  EXPECT_NEAR(AngleBetweenDeg({1, 0, 0}, {1, 1e-9, 0}), 1e-9 / kDeg, 1e-15);
  EXPECT_THROW(AngleBetweenDeg({0, 0, 0}, {1, 0, 0}), Error);
}

TEST(Similarity, SymmetricCamerasOnlyChangeTheViewingDirection) {
  // Cameras at +-10 degrees about the normal: equal incidence (s2 = 1), 20
  // degrees between the rays (s1 = exp(-20^2 / (2 * 15^2))).
  const Eigen::Vector3d P(0, 0, 0), n(0, 0, 1);
  const PatchSimilarityTerms t = PatchSimilarityTermsOf(P, n, AtAngle(10), AtAngle(-10));
  EXPECT_NEAR(t.intersection_deg, 20, 1e-9);
  EXPECT_NEAR(t.incidence_i_deg, 10, 1e-9);
  EXPECT_NEAR(t.incidence_j_deg, 10, 1e-9);
  EXPECT_NEAR(t.s2, 1.0, 1e-12);
  EXPECT_NEAR(t.s1, std::exp(-400.0 / 450.0), 1e-12);
  EXPECT_NEAR(PatchSimilarity(P, n, AtAngle(10), AtAngle(-10)), std::exp(-400.0 / 450.0), 1e-12);
}

TEST(Similarity, OneCameraOnTheNormalOneAtThirty) {
  // Intersection 30 degrees: s1 = exp(-900/450) = exp(-2); incidences 0 and
  // 30: s2 = exp(-900/800); S = exp(-3.125) = 0.04394.
  const Eigen::Vector3d P(0, 0, 0), n(0, 0, 1);
  const PatchSimilarityTerms t = PatchSimilarityTermsOf(P, n, AtAngle(0), AtAngle(30, 4.0));
  EXPECT_NEAR(t.s1, std::exp(-2.0), 1e-12);
  EXPECT_NEAR(t.s2, std::exp(-1.125), 1e-12);
  EXPECT_NEAR(t.value, std::exp(-3.125), 1e-12);
  EXPECT_NEAR(t.value, 0.043937, 1e-6);
}

TEST(Similarity, InvariantToPointPositionNormalLengthAndSign) {
  const Eigen::Vector3d P(1, 2, 3), n(0, 0, 1);
  const double s = PatchSimilarity(P, n, P + AtAngle(0), P + AtAngle(30));
  EXPECT_NEAR(s, std::exp(-3.125), 1e-12);
  EXPECT_NEAR(PatchSimilarity(P, 5 * n, P + AtAngle(0), P + AtAngle(30)), s, 1e-12);
  // A flipped normal turns both incidence angles into 180 - angle: same gap.
  EXPECT_NEAR(PatchSimilarity(P, -n, P + AtAngle(0), P + AtAngle(30)), s, 1e-12);
  // Symmetric in the two cameras.
  EXPECT_NEAR(PatchSimilarity(P, n, P + AtAngle(30), P + AtAngle(0)), s, 1e-12);
}

TEST(Similarity, IdenticalCamerasGiveOne) {
  const Eigen::Vector3d P(0, 0, 0), n(0.3, -0.2, 1);
  EXPECT_DOUBLE_EQ(PatchSimilarity(P, n, AtAngle(40), AtAngle(40)), 1.0);
  // Same direction, different distance: still the same viewpoint change of 0.
  EXPECT_NEAR(PatchSimilarity(P, n, AtAngle(40, 3), AtAngle(40, 30)), 1.0, 1e-12);
}

TEST(Similarity, CustomSigmas) {
  SimilarityOptions o;
  o.sigma_intersection_deg = 30;
  o.sigma_incidence_deg = 10;
  const Eigen::Vector3d P(0, 0, 0), n(0, 0, 1);
  EXPECT_NEAR(PatchSimilarity(P, n, AtAngle(0), AtAngle(30), o),
              std::exp(-900.0 / 1800.0) * std::exp(-900.0 / 200.0), 1e-12);
}

TEST(Similarity, Errors) {
  SimilarityOptions o;
  o.sigma_intersection_deg = 0;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.sigma_incidence_deg = std::nan("");
  EXPECT_THROW(o.Check(), Error);
  const Eigen::Vector3d P(0, 0, 0), n(0, 0, 1);
  EXPECT_THROW(PatchSimilarity(P, n, P, AtAngle(10)), Error);
  EXPECT_THROW(PatchSimilarity(P, Eigen::Vector3d::Zero(), AtAngle(0), AtAngle(10)), Error);
  EXPECT_THROW(ImageSimilarity({}), Error);
}

TEST(Similarity, ImageSimilarityIsTheMean) {
  EXPECT_DOUBLE_EQ(ImageSimilarity({0.5}), 0.5);
  EXPECT_DOUBLE_EQ(ImageSimilarity({1.0, 0.5, 0.0}), 0.5);
}

}  // namespace
}  // namespace geodesc
