#include "colmap/camera.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "util/error.h"

namespace geodesc::colmap {
namespace {

struct ModelInfo {
  const char* name;
  int num_params;
};

// Indexed by model id, in COLMAP 3.8's order.
constexpr std::array<ModelInfo, 11> kModels = {{
    {"SIMPLE_PINHOLE", 3},
    {"PINHOLE", 4},
    {"SIMPLE_RADIAL", 4},
    {"RADIAL", 5},
    {"OPENCV", 8},
    {"OPENCV_FISHEYE", 8},
    {"FULL_OPENCV", 12},
    {"FOV", 5},
    {"SIMPLE_RADIAL_FISHEYE", 4},
    {"RADIAL_FISHEYE", 5},
    {"THIN_PRISM_FISHEYE", 12},
}};

const ModelInfo& Info(int model_id) {
  Check(IsKnownCameraModel(model_id), "unknown COLMAP camera model id " + std::to_string(model_id));
  return kModels[static_cast<size_t>(model_id)];
}

}  // namespace

bool IsKnownCameraModel(int model_id) {
  return model_id >= 0 && model_id < static_cast<int>(kModels.size());
}

std::string CameraModelName(int model_id) { return Info(model_id).name; }

int CameraModelIdFromName(const std::string& name) {
  for (size_t i = 0; i < kModels.size(); ++i) {
    if (name == kModels[i].name) return static_cast<int>(i);
  }
  throw Error("unknown COLMAP camera model '" + name + "'");
}

int CameraModelNumParams(int model_id) { return Info(model_id).num_params; }

bool CanProjectCameraModel(int model_id) {
  return model_id >= kSimplePinhole && model_id <= kOpenCV;
}

Camera DefaultSimpleRadialCamera(int width, int height) {
  Camera camera;
  camera.model_id = kSimpleRadial;
  camera.width = width;
  camera.height = height;
  camera.params = {1.2 * std::max(width, height), width / 2.0, height / 2.0, 0.0};
  return camera;
}

void ValidateCamera(const Camera& camera, const std::string& context) {
  Check(IsKnownCameraModel(camera.model_id),
        context + ": unknown camera model id " + std::to_string(camera.model_id));
  const ModelInfo& info = Info(camera.model_id);
  Check(static_cast<int>(camera.params.size()) == info.num_params,
        context + ": camera model " + info.name + " needs " + std::to_string(info.num_params) +
            " parameters, got " + std::to_string(camera.params.size()));
  Check(camera.width > 0 && camera.height > 0,
        context + ": camera size " + std::to_string(camera.width) + "x" +
            std::to_string(camera.height) + " is not positive");
  for (double p : camera.params) {
    Check(std::isfinite(p), context + ": camera parameter is not finite");
  }
}

Eigen::Vector2d ProjectToPixel(const Camera& camera, const Eigen::Vector3d& point_in_camera) {
  Check(CanProjectCameraModel(camera.model_id),
        "projection is not implemented for camera model " + CameraModelName(camera.model_id));
  Check(static_cast<int>(camera.params.size()) == CameraModelNumParams(camera.model_id),
        "camera " + std::to_string(camera.camera_id) + ": wrong number of parameters");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(point_in_camera.z() > 0)) return {nan, nan};

  const double u = point_in_camera.x() / point_in_camera.z();
  const double v = point_in_camera.y() / point_in_camera.z();
  const std::vector<double>& p = camera.params;
  const double r2 = u * u + v * v;
  // Distortion as COLMAP applies it: on normalised coordinates, then the
  // focal length and principal point.
  switch (camera.model_id) {
    case kSimplePinhole:
      return {p[0] * u + p[1], p[0] * v + p[2]};
    case kPinhole:
      return {p[0] * u + p[2], p[1] * v + p[3]};
    case kSimpleRadial: {
      const double radial = p[3] * r2;
      return {p[0] * u * (1 + radial) + p[1], p[0] * v * (1 + radial) + p[2]};
    }
    case kRadial: {
      const double radial = p[3] * r2 + p[4] * r2 * r2;
      return {p[0] * u * (1 + radial) + p[1], p[0] * v * (1 + radial) + p[2]};
    }
    case kOpenCV: {
      const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7];
      const double radial = k1 * r2 + k2 * r2 * r2;
      const double uv = u * v;
      const double du = u * radial + 2 * p1 * uv + p2 * (r2 + 2 * u * u);
      const double dv = v * radial + 2 * p2 * uv + p1 * (r2 + 2 * v * v);
      return {p[0] * (u + du) + p[2], p[1] * (v + dv) + p[3]};
    }
    default:
      break;
  }
  throw Error("projection is not implemented for camera model " + CameraModelName(camera.model_id));
}

Eigen::Matrix3d CalibrationMatrix(const Camera& camera) {
  Check(CanProjectCameraModel(camera.model_id),
        "projection is not implemented for camera model " + CameraModelName(camera.model_id));
  Check(static_cast<int>(camera.params.size()) == CameraModelNumParams(camera.model_id),
        "camera " + std::to_string(camera.camera_id) + ": wrong number of parameters");
  const std::vector<double>& p = camera.params;
  const bool two_focals = camera.model_id == kPinhole || camera.model_id == kOpenCV;
  const int c = two_focals ? 2 : 1;  // where the principal point starts
  Eigen::Matrix3d K;
  K << p[0], 0, p[c], 0, two_focals ? p[1] : p[0], p[c + 1], 0, 0, 1;
  return K;
}

Eigen::Matrix2d ProjectionJacobian(const Camera& camera, const Eigen::Vector2d& normalized) {
  // By differences rather than per model: exact for every model ProjectToPixel knows.
  constexpr double kStep = 1e-7;
  Eigen::Matrix2d J;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[k] = kStep;
    const Eigen::Vector3d q(normalized.x(), normalized.y(), 1);
    J.col(k) = (ProjectToPixel(camera, q + d) - ProjectToPixel(camera, q - d)) / (2 * kStep);
  }
  return J;
}

Eigen::Vector2d PixelToNormalized(const Camera& camera, const Eigen::Vector2d& pixel) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix3d K = CalibrationMatrix(camera);
  // Start from the undistorted guess; the Jacobian by central differences
  // keeps this exact for every model ProjectToPixel knows.
  Eigen::Vector2d uv((pixel.x() - K(0, 2)) / K(0, 0), (pixel.y() - K(1, 2)) / K(1, 1));
  auto project = [&](const Eigen::Vector2d& q) { return ProjectToPixel(camera, Eigen::Vector3d(q.x(), q.y(), 1)); };
  for (int iteration = 0; iteration < 20; ++iteration) {
    const Eigen::Vector2d residual = project(uv) - pixel;
    if (!residual.allFinite()) return {nan, nan};
    if (residual.norm() < 1e-6) return uv;
    const Eigen::Matrix2d J = ProjectionJacobian(camera, uv);
    if (!(std::abs(J.determinant()) > 1e-12)) return {nan, nan};
    uv -= J.inverse() * residual;
  }
  const Eigen::Vector2d residual = project(uv) - pixel;
  return residual.allFinite() && residual.norm() < 1e-6 ? uv : Eigen::Vector2d(nan, nan);
}

}  // namespace geodesc::colmap
