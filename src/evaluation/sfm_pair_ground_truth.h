// Ground truth for image pairs of a COLMAP reconstruction (a training scene's
// SfM model): a match is correct within a few pixels of the epipolar lines of
// the two reconstructed cameras, each keypoint's lens distortion undone
// first. The ratio benchmark calibrates a model's ratio this way on real
// pairs of the held-out training scenes, where the eval/ sets must not be
// used. (Like the Strecha check, a wrong match along the line passes.)
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "colmap/sparse_model.h"
#include "evaluation/ground_truth_cameras.h"

namespace geodesc {

struct SfmPair {
  uint32_t image_a = 0, image_b = 0;  // image ids, image_a < image_b
  int shared_points = 0;              // 3D points both images observe
};

// Pairs of registered images that observe at least `min_shared` common 3D
// points; where there are more than `count`, `count` of them spread evenly
// over the list sorted by shared points, so that near and wide pairs are both
// in. Deterministic.
std::vector<SfmPair> SelectSfmPairs(const colmap::SparseModel& model, int count, int min_shared);

// One pair's epipolar check in pixels.
class SfmEpipolarJudge {
 public:
  // Throws Error for an image id the model lacks or a camera model without
  // projection support.
  SfmEpipolarJudge(const colmap::SparseModel& model, uint32_t image_a, uint32_t image_b);

  // The larger of the two point-to-epipolar-line distances of keypoints (OpenCV
  // convention: the first pixel's centre is (0, 0)) in image a and image b, on
  // the undistorted images; NaN where a keypoint cannot be undistorted.
  double Distance(const Eigen::Vector2d& keypoint_a, const Eigen::Vector2d& keypoint_b) const;

 private:
  colmap::Camera camera_a_, camera_b_;
  GroundTruthCamera pinhole_a_, pinhole_b_;  // the same cameras without distortion
  Eigen::Matrix3d F_;                        // on undistorted pixels
};

}  // namespace geodesc
