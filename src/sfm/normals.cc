#include "sfm/normals.h"

#include <omp.h>

#include <string>
#include <utility>

#include "sfm/kd_tree.h"
#include "sfm/local_plane.h"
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
      // k + 1: the point itself is among the nearest.
      const LocalPlane plane = FitLocalPlane(tree, p, options.k + 1, options.min_points, &neighbours);
      if (!plane.valid) continue;
      Eigen::Vector3d normal = plane.normal;

      Eigen::Vector3d towards = Eigen::Vector3d::Zero();
      for (const Observation& obs : scene.points[pi].track) {
        const Eigen::Vector3d ray = centres[obs.image] - p;
        const double len = ray.norm();
        if (len > 0) towards += ray / len;
      }
      if (normal.dot(towards) < 0) normal = -normal;

      result.normals[pi] = normal;
      result.surface_variation[pi] = plane.surface_variation;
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
