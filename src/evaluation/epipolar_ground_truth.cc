#include "evaluation/epipolar_ground_truth.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace geodesc {

Eigen::Matrix3d FundamentalFromCameras(const GroundTruthCamera& a, const GroundTruthCamera& b) {
  // x_cam = R (X - C): camera b sees a's frame through R_ab = R_b R_a^T, t_ab = R_b (C_a - C_b).
  const Eigen::Matrix3d R = b.R_world_to_camera * a.R_world_to_camera.transpose();
  const Eigen::Vector3d t = b.R_world_to_camera * (a.center - b.center);
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  return b.K.inverse().transpose() * (tx * R) * a.K.inverse();
}

double SymmetricEpipolarDistance(const Eigen::Matrix3d& F, const Eigen::Vector2d& xa, const Eigen::Vector2d& xb) {
  const Eigen::Vector3d pa(xa.x(), xa.y(), 1), pb(xb.x(), xb.y(), 1);
  const Eigen::Vector3d line_b = F * pa, line_a = F.transpose() * pb;
  const double e = pb.dot(line_b);
  const double db = std::abs(e) / std::hypot(line_b.x(), line_b.y());
  const double da = std::abs(e) / std::hypot(line_a.x(), line_a.y());
  return std::max(da, db);
}

}  // namespace geodesc
