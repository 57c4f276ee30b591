// The local plane as each image sees it: the Jacobian against finite
// differences of the projection, and the relative transform of two views
// against the plane-induced homography, an independent closed form.
#include "sfm/plane_jacobian.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "support/error_of.h"
#include "synthetic_scene.h"

namespace geodesc {
namespace {

TEST(TangentBasis, OrthonormalAndOrientedAgainstTheNormal) {
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, -2, 0), Eigen::Vector3d(1, 1, 1),
                                   Eigen::Vector3d(-0.3, 0.9, 0.1)}) {
    const Eigen::Matrix<double, 3, 2> B = TangentBasis(n);
    EXPECT_LT((B.transpose() * B - Eigen::Matrix2d::Identity()).norm(), 1e-12);
    EXPECT_LT((B.col(0).cross(B.col(1)) + n.normalized()).norm(), 1e-12);
    EXPECT_LT((TangentBasis(3 * n) - B).norm(), 1e-12) << "a function of the normal's direction alone";
  }
  EXPECT_NE(testing::ErrorOf([] { TangentBasis(Eigen::Vector3d::Zero()); }).find("zero"), std::string::npos);
}

// The Jacobian of the homography x -> H x (pixels) at p.
Eigen::Matrix2d HomographyJacobianAt(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  const Eigen::Vector3d h = H * p.homogeneous();
  return (H.topLeftCorner<2, 2>() - h.head<2>() / h.z() * H.block<1, 2>(2, 0)) / h.z();
}

TEST(PlaneToImageJacobian, MatchesFiniteDifferencesAndThePlaneHomography) {
  // A plane through P tilted 35 degrees off z = 0, seen by two cameras from its front side.
  const Eigen::Vector3d P(0.4, -0.3, 0.2);
  const Eigen::Vector3d n = Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 0.5, 0).normalized()) * Eigen::Vector3d::UnitZ();
  const ViewCamera ci = testing::LookAtCamera({2, -6, 9}, {0, 0, 0}, 900);
  ViewCamera cj = testing::LookAtCamera({-4, 1, 8}, {0.5, 0, 0}, 650);
  cj.K(0, 1) = 3;  // some skew: the formula must not assume it away
  const Eigen::Matrix<double, 3, 2> B = TangentBasis(n);
  auto project = [](const ViewCamera& c, const Eigen::Vector3d& X) {
    const Eigen::Vector3d h = c.K * (c.R * X + c.t);
    return Eigen::Vector2d(h.head<2>() / h.z());
  };
  for (const ViewCamera* c : std::initializer_list<const ViewCamera*>{&ci, &cj}) {
    const Eigen::Matrix2d J = PlaneToImageJacobian(*c, P, B);
    Eigen::Matrix2d numeric;
    const double e = 1e-6;
    for (int k = 0; k < 2; ++k)
      numeric.col(k) = (project(*c, P + e * B.col(k)) - project(*c, P - e * B.col(k))) / (2 * e);
    EXPECT_LT((J - numeric).norm(), 1e-6 * J.norm());
    EXPECT_GT(J.determinant(), 0) << "a camera in front of the plane";
  }
  // X_j = (R_ij + t_ij n_i^T / c_i) X_i on the plane n_i . X_i = c_i (camera i's coordinates).
  const Eigen::Matrix3d Rij = cj.R * ci.R.transpose();
  const Eigen::Vector3d tij = cj.t - Rij * ci.t, ni = ci.R * n;
  const double c = ni.dot(ci.R * P + ci.t);
  const Eigen::Matrix3d H = cj.K * (Rij + tij * ni.transpose() / c) * ci.K.inverse();
  const Eigen::Matrix2d relative = PlaneToImageJacobian(cj, P, B) * PlaneToImageJacobian(ci, P, B).inverse();
  const Eigen::Matrix2d truth = HomographyJacobianAt(H, project(ci, P));
  EXPECT_LT((relative - truth).norm(), 1e-9 * truth.norm());
  EXPECT_GT(truth.determinant(), 0);

  ViewCamera behind = ci;
  behind.R = -ci.R;
  behind.t = -ci.t;
  EXPECT_NE(testing::ErrorOf([&] { PlaneToImageJacobian(behind, P, B); }).find("not in front"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
