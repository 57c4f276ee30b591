#include "sfm/plane_jacobian.h"

#include <Eigen/Geometry>  // cross()
#include <cmath>

#include "util/error.h"

namespace geodesc {

Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& normal) {
  Check(normal.allFinite() && normal.squaredNorm() > 0, "TangentBasis: zero or non-finite normal");
  const Eigen::Vector3d n = normal.normalized();
  // The coordinate axis least aligned with n: far from parallel, so e1 is well conditioned.
  Eigen::Index axis = 0;
  n.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d e1 = Eigen::Vector3d::Unit(axis).cross(n).normalized();
  Eigen::Matrix<double, 3, 2> basis;
  basis.col(0) = e1;
  basis.col(1) = e1.cross(n);  // e1 x (e1 x n) = -n
  return basis;
}

Eigen::Matrix2d PlaneToImageJacobian(const ViewCamera& camera, const Eigen::Vector3d& point,
                                     const Eigen::Matrix<double, 3, 2>& basis) {
  const Eigen::Vector3d h = camera.K * (camera.R * point + camera.t);
  Check(h.allFinite() && h.z() > 0, "PlaneToImageJacobian: the point is not in front of the camera");
  // pixel = h.xy / h.z with dh = K R basis d(s, t).
  const Eigen::Matrix<double, 3, 2> dh = camera.K * camera.R * basis;
  const Eigen::Vector2d pixel = h.head<2>() / h.z();
  return (dh.topRows<2>() - pixel * dh.row(2)) / h.z();
}

}  // namespace geodesc
