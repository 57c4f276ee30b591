// COLMAP cameras: the model table (ids, names, parameter counts as COLMAP 3.8
// numbers them) and the projection of camera-frame points to pixels.
// Pixels follow COLMAP's convention: (0, 0) is the top-left corner of the
// first pixel, whose centre is (0.5, 0.5).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace geodesc::colmap {

// Model ids as stored in COLMAP databases and binary models.
enum CameraModelId : int {
  kSimplePinhole = 0,  // f, cx, cy
  kPinhole = 1,        // fx, fy, cx, cy
  kSimpleRadial = 2,   // f, cx, cy, k
  kRadial = 3,         // f, cx, cy, k1, k2
  kOpenCV = 4,         // fx, fy, cx, cy, k1, k2, p1, p2
  kOpenCVFisheye = 5,  // read/written only, no projection
  kFullOpenCV = 6,
  kFOV = 7,
  kSimpleRadialFisheye = 8,
  kRadialFisheye = 9,
  kThinPrismFisheye = 10,
};

bool IsKnownCameraModel(int model_id);
// Throw Error for an unknown id / name.
std::string CameraModelName(int model_id);
int CameraModelIdFromName(const std::string& name);
int CameraModelNumParams(int model_id);
// True for the models ProjectToPixel supports (ids 0..4).
bool CanProjectCameraModel(int model_id);

struct Camera {
  uint32_t camera_id = 0;  // 0 = let the database assign one
  int model_id = kSimpleRadial;
  int width = 0;
  int height = 0;
  std::vector<double> params;
  bool prior_focal_length = false;  // database only: focal length is trusted (EXIF)
};

// COLMAP's guess for an uncalibrated image: SIMPLE_RADIAL with
// f = 1.2 * max(width, height), principal point at the image centre, k = 0.
Camera DefaultSimpleRadialCamera(int width, int height);

// Throws Error (prefixed with `context`) unless the model is known, the
// parameter count matches, the size is positive and all parameters are finite.
void ValidateCamera(const Camera& camera, const std::string& context);

// Projects a point in camera coordinates (z forward) to a pixel, applying the
// model's distortion. Throws Error for models without projection support.
// Points at or behind the camera (z <= 0) give NaN.
Eigen::Vector2d ProjectToPixel(const Camera& camera, const Eigen::Vector3d& point_in_camera);

// The inverse for z = 1: the normalised coordinates (x/z, y/z) that project to
// `pixel`, the distortion undone by Gauss-Newton on ProjectToPixel (a few
// steps: COLMAP's distortions are mild). NaN where it does not converge to
// within 1e-6 px, e.g. outside the range where the distortion is invertible.
Eigen::Vector2d PixelToNormalized(const Camera& camera, const Eigen::Vector2d& pixel);

// d pixel / d (u, v) at the normalised coordinates (u, v) (z = 1), the
// model's distortion included: how the lens stretches a small neighbourhood.
// Central differences on ProjectToPixel (exact to about 1e-9 of the focal
// length for COLMAP's polynomial distortions); NaN where the projection is.
Eigen::Matrix2d ProjectionJacobian(const Camera& camera, const Eigen::Vector2d& normalized);

// The pinhole part of the model, K = [fx 0 cx; 0 fy cy; 0 0 1] in COLMAP's
// pixel convention (fy = fx for the one-focal models); the distortion is left
// out. Throws Error for models without projection support.
Eigen::Matrix3d CalibrationMatrix(const Camera& camera);

}  // namespace geodesc::colmap
