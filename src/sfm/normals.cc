#include "sfm/normals.h"

#include <omp.h>

#include <Eigen/Eigenvalues>
#include <string>
#include <utility>

#include "sfm/kd_tree.h"
#include "util/error.h"

namespace geodesc {

void NormalOptions::Check() const {
  geodesc::Check(k >= 2, "normals: k must be >= 2, got " + std::to_string(k));
  geodesc::Check(min_points >= 3 && min_points <= k + 1,
                 "normals: min_points must be in [3, k + 1], got " + std::to_string(min_points));
  geodesc::Check(num_threads >= 0,
                 "normals: num_threads must be >= 0, got " + std::to_string(num_threads));
}

NormalResult EstimateNormals(const SceneGeometry& scene, const std::vector<bool>& keep,
                             const NormalOptions& options) {
  options.Check();
  CheckSceneGeometry(scene, "EstimateNormals");
  CheckKeepMask(scene, keep, "EstimateNormals");

  const size_t n = scene.points.size();
  NormalResult result;
  result.normals.assign(n, Eigen::Vector3d::Zero());
  result.surface_variation.assign(n, 0.0);
  result.valid.assign(n, false);

  std::vector<int> kept;  // tree index -> point index
  std::vector<Eigen::Vector3d> positions;
  for (size_t i = 0; i < n; ++i) {
    if (!IsKept(keep, i)) continue;
    kept.push_back(static_cast<int>(i));
    positions.push_back(scene.points[i].xyz);
  }
  const KdTree3 tree(std::move(positions));

  std::vector<Eigen::Vector3d> centres(scene.cameras.size());
  for (size_t c = 0; c < centres.size(); ++c) centres[c] = scene.cameras[c].Centre();

  // Written per point by one thread each; std::vector<bool> packs bits, so the
  // flags go through a byte array.
  std::vector<char> valid(n, 0);
  const int threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();
#pragma omp parallel num_threads(threads)
  {
    std::vector<std::pair<double, int>> neighbours;
    neighbours.reserve(options.k + 1);
#pragma omp for schedule(dynamic, 512)
    for (long long t = 0; t < static_cast<long long>(kept.size()); ++t) {
      const int pi = kept[t];
      const Eigen::Vector3d& p = scene.points[pi].xyz;
      tree.Nearest(p, options.k + 1, &neighbours);  // includes the point itself
      if (static_cast<int>(neighbours.size()) < options.min_points) continue;

      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& nb : neighbours) mean += tree.point(nb.second);
      mean /= static_cast<double>(neighbours.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const auto& nb : neighbours) {
        const Eigen::Vector3d d = tree.point(nb.second) - mean;
        cov += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(cov);  // eigenvalues ascending
      const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
      const double total = lambda.sum();
      // Collinear or coincident neighbours leave the plane undetermined.
      if (!(total > 0) || lambda[1] <= 1e-9 * lambda[2]) continue;
      Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
      if (!normal.allFinite()) continue;

      Eigen::Vector3d towards = Eigen::Vector3d::Zero();
      for (const Observation& obs : scene.points[pi].track) {
        const Eigen::Vector3d ray = centres[obs.image] - p;
        const double len = ray.norm();
        if (len > 0) towards += ray / len;
      }
      if (normal.dot(towards) < 0) normal = -normal;

      result.normals[pi] = normal;
      result.surface_variation[pi] = lambda[0] / total;
      valid[pi] = 1;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    result.valid[i] = valid[i] != 0;
    result.num_valid += valid[i] != 0;
  }
  return result;
}

}  // namespace geodesc
