#include "sfm/local_plane.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace geodesc {

LocalPlane FitLocalPlane(const KdTree3& tree, const Eigen::Vector3d& query, int count,
                         int min_points, std::vector<std::pair<double, int>>* scratch) {
  LocalPlane plane;
  tree.Nearest(query, count, scratch);
  const std::vector<std::pair<double, int>>& nbs = *scratch;
  double distance_sum = 0;
  int distance_count = 0;
  for (const auto& nb : nbs) {
    if (nb.first > 0) {
      distance_sum += std::sqrt(nb.first);
      ++distance_count;
    }
  }
  if (distance_count > 0) plane.mean_distance = distance_sum / distance_count;
  if (static_cast<int>(nbs.size()) < min_points) return plane;

  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& nb : nbs) mean += tree.point(nb.second);
  mean /= static_cast<double>(nbs.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& nb : nbs) {
    const Eigen::Vector3d d = tree.point(nb.second) - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);  // eigenvalues ascending
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
  const double total = lambda.sum();
  // Collinear or coincident points leave the plane undetermined.
  if (!(total > 0) || lambda[1] <= 1e-9 * lambda[2]) return plane;
  const Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
  if (!normal.allFinite()) return plane;
  plane.normal = normal;
  plane.surface_variation = lambda[0] / total;
  plane.valid = true;
  return plane;
}

}  // namespace geodesc
