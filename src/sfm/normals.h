// Surface normals of a sparse point cloud (paper §3.3 needs the normal at each
// 3D point for the patch similarity). The paper takes vertex normals from a
// mesh; without one we fit a plane to each point's k nearest neighbours (local
// PCA: the normal is the direction of least variance) and orient it towards
// the cameras that see the point, which is the side the surface faces.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "sfm/scene_geometry.h"

namespace geodesc {

struct NormalOptions {
  // Neighbours per fit, not counting the point itself: enough to average out
  // SfM noise, few enough to stay on one facet of a curved or creased surface.
  int k = 16;
  // A fit needs this many points (the point included); sparser neighbourhoods
  // (fewer kept points in the whole cloud) get no normal.
  int min_points = 5;
  // OpenMP threads; 0 = OpenMP's default.
  int num_threads = 0;

  // Throws Error on a value outside its range.
  void Check() const;
};

struct NormalResult {
  // Unit normals, oriented towards the observing cameras; Zero() where
  // valid[i] is false (discarded point, too few neighbours, or a degenerate,
  // collinear neighbourhood).
  std::vector<Eigen::Vector3d> normals;
  // lambda_min / (lambda_0 + lambda_1 + lambda_2) of the neighbourhood: 0 on a
  // plane, 1/3 for isotropic scatter; a confidence measure for the normal.
  std::vector<double> surface_variation;
  std::vector<bool> valid;
  size_t num_valid = 0;
};

// Normals for the points of `scene` kept by `keep` (empty = all). Only kept
// points take part in the fits, so outliers removed by the visibility filter
// do not tilt their neighbours' normals.
NormalResult EstimateNormals(const SceneGeometry& scene, const std::vector<bool>& keep = {},
                             const NormalOptions& options = {});

}  // namespace geodesc
