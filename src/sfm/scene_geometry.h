// The geometry of a sparse reconstruction, independent of any SfM file format:
// calibrated cameras and 3D points with their tracks. The training-data
// pipeline (visibility filter, normals, similarities, match sets) works on this;
// a separate module converts a COLMAP model into it.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace geodesc {

// A pinhole camera, world-to-camera: x_cam = R * X + t, pixel ~ K * x_cam.
struct ViewCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  int width = 0;
  int height = 0;

  // The projection centre in world coordinates (R * C + t = 0).
  Eigen::Vector3d Centre() const { return -R.transpose() * t; }
};

// One image measurement of a 3D point.
struct Observation {
  int image = -1;     // index into SceneGeometry::cameras
  int keypoint = -1;  // index of the keypoint in that image
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // pixel position
};

struct ScenePoint {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::vector<Observation> track;
};

struct SceneGeometry {
  std::vector<ViewCamera> cameras;
  std::vector<ScenePoint> points;
};

// Throws Error unless every coordinate is finite and every observation names an
// existing camera; `what` prefixes the message (e.g. the caller's name).
void CheckSceneGeometry(const SceneGeometry& scene, const char* what);

// A keep mask is either empty (keep everything) or one flag per point; throws
// Error on a size mismatch.
void CheckKeepMask(const SceneGeometry& scene, const std::vector<bool>& keep, const char* what);

inline bool IsKept(const std::vector<bool>& keep, size_t point) {
  return keep.empty() || keep[point];
}

}  // namespace geodesc
