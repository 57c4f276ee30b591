#include "colmap/model_statistics.h"

#include "util/error.h"

namespace geodesc::colmap {

ModelStatistics ComputeStatistics(const SparseModel& model) {
  ModelStatistics stats;
  stats.num_cameras = model.cameras.size();
  stats.num_registered_images = model.images.size();
  stats.num_points3D = model.points3D.size();
  double error_sum = 0;
  size_t num_errors = 0;
  for (const auto& [id, point] : model.points3D) {
    stats.num_observations += point.track.size();
    // COLMAP marks points whose error was never computed with -1.
    if (point.error >= 0) {
      error_sum += point.error;
      ++num_errors;
    }
  }
  if (stats.num_points3D > 0)
    stats.mean_track_length = double(stats.num_observations) / stats.num_points3D;
  if (stats.num_registered_images > 0) {
    stats.mean_observations_per_image =
        double(stats.num_observations) / stats.num_registered_images;
  }
  if (num_errors > 0) stats.mean_reprojection_error = error_sum / num_errors;
  return stats;
}

LargestModel FindLargestModel(const std::vector<std::string>& model_dirs) {
  Check(!model_dirs.empty(), "no sparse models to choose from (the mapper reconstructed nothing)");
  LargestModel best;
  bool have_best = false;
  for (const std::string& dir : model_dirs) {
    SparseModel model = ReadSparseModel(dir);
    const ModelStatistics stats = ComputeStatistics(model);
    const bool better = !have_best ||
                        stats.num_registered_images > best.statistics.num_registered_images ||
                        (stats.num_registered_images == best.statistics.num_registered_images &&
                         stats.num_points3D > best.statistics.num_points3D);
    if (better) {
      best = {dir, std::move(model), stats};
      have_best = true;
    }
  }
  return best;
}

}  // namespace geodesc::colmap
