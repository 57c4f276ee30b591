// Ground truth for image pairs of a calibrated multi-view set: a match is
// correct when it lies within a few pixels of the epipolar lines that the
// true cameras define. (Weaker than a homography: a wrong match along the
// line passes; it is the check the ETH-style sets allow without depth.)
#pragma once

#include <Eigen/Core>

#include "evaluation/ground_truth_cameras.h"

namespace geodesc {

// F with x_b^T F x_a = 0 for pixels (x, y, 1) of the two images.
Eigen::Matrix3d FundamentalFromCameras(const GroundTruthCamera& a, const GroundTruthCamera& b);

// The larger of the two point-to-epipolar-line distances, in pixels.
double SymmetricEpipolarDistance(const Eigen::Matrix3d& F, const Eigen::Vector2d& xa, const Eigen::Vector2d& xb);

}  // namespace geodesc
