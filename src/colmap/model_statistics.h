// Summary numbers of a sparse reconstruction, as `colmap model_analyzer`
// reports them and as the GeoDesc paper's SfM tables list them.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "colmap/sparse_model.h"

namespace geodesc::colmap {

struct ModelStatistics {
  size_t num_cameras = 0;
  size_t num_registered_images = 0;
  size_t num_points3D = 0;
  size_t num_observations = 0;   // sum of track lengths
  double mean_track_length = 0;  // observations / points
  double mean_observations_per_image = 0;
  double mean_reprojection_error = 0;  // mean of the points' errors (those >= 0), pixels
};

ModelStatistics ComputeStatistics(const SparseModel& model);

struct LargestModel {
  std::string dir;
  SparseModel model;
  ModelStatistics statistics;
};

// Reads every directory and returns the one with the most registered images
// (ties: most points). Throws Error if `model_dirs` is empty.
LargestModel FindLargestModel(const std::vector<std::string>& model_dirs);

}  // namespace geodesc::colmap
