// A plane fitted to a point's k nearest neighbours (local PCA): the normal is
// the direction of least variance. Shared by the normal estimation and the
// visibility filter, which also needs the neighbourhood's size.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "sfm/kd_tree.h"

namespace geodesc {

struct LocalPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, sign arbitrary; Zero() if !valid
  // lambda_min / (lambda_0 + lambda_1 + lambda_2): 0 on a plane, 1/3 for
  // isotropic scatter.
  double surface_variation = 0;
  // Mean distance from the query to its neighbours at non-zero distance: the
  // local sampling scale (0 if there are none).
  double mean_distance = 0;
  bool valid = false;  // enough points, not collinear
};

// Fits a plane to the `count` points of `tree` nearest to `query` (the query
// itself among them when it is in the tree). Invalid when fewer than
// `min_points` are found or they are (nearly) collinear. `scratch` is reused.
LocalPlane FitLocalPlane(const KdTree3& tree, const Eigen::Vector3d& query, int count,
                         int min_points, std::vector<std::pair<double, int>>* scratch);

}  // namespace geodesc
