// COLMAP sparse reconstructions (cameras, images, points3D) in COLMAP 3.8's
// binary (.bin) and text (.txt) formats, and the geometry to use them:
// world-to-camera rotation from qvec, camera centres, reprojection.
// Readers validate everything (counts against the bytes left, model ids,
// cross-references, NaN): a corrupt or truncated file throws Error.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "colmap/camera.h"

namespace geodesc::colmap {

struct Point2D {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // COLMAP pixel convention
  int64_t point3D_id = -1;                       // -1: not triangulated
};

// A registered image: X_camera = R(qvec) * X_world + tvec.
struct Image {
  uint32_t image_id = 0;
  Eigen::Vector4d qvec = Eigen::Vector4d(1, 0, 0, 0);  // w, x, y, z
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();
  uint32_t camera_id = 0;
  std::string name;
  std::vector<Point2D> points2D;
};

struct TrackElement {
  uint32_t image_id = 0;
  uint32_t point2D_idx = 0;  // index into that image's points2D
};

struct Point3D {
  int64_t point3D_id = 0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<uint8_t, 3> rgb = {0, 0, 0};
  double error = -1;  // mean reprojection error in pixels; -1 when unknown
  std::vector<TrackElement> track;
};

struct SparseModel {
  std::map<uint32_t, Camera> cameras;
  std::map<uint32_t, Image> images;
  std::map<int64_t, Point3D> points3D;
};

enum class ModelFormat { kBinary, kText };

// Which format `dir` holds; throws Error naming what is missing.
ModelFormat DetectModelFormat(const std::string& dir);
// Reads whichever format is present (binary preferred).
SparseModel ReadSparseModel(const std::string& dir);
SparseModel ReadSparseModel(const std::string& dir, ModelFormat format);
// Writes cameras, images and points3D (.bin or .txt) into `dir`, creating it.
void WriteSparseModel(const SparseModel& model, const std::string& dir, ModelFormat format);

// Throws Error (prefixed with `context`) if any image refers to a missing
// camera or point, or any track to a missing image or an out-of-range point.
void ValidateSparseModel(const SparseModel& model, const std::string& context);

// World-to-camera rotation of a (not necessarily unit) quaternion w, x, y, z.
Eigen::Matrix3d QvecToRotation(const Eigen::Vector4d& qvec);
// -R^T t: the camera centre in world coordinates.
Eigen::Vector3d CameraCenter(const Image& image);
// The pixel (COLMAP convention) where world point X appears, with the
// camera's distortion; NaN if X is behind the camera.
Eigen::Vector2d ProjectPoint(const Camera& camera, const Image& image, const Eigen::Vector3d& X);

}  // namespace geodesc::colmap
