// Camera accuracy of a reconstruction against ground truth (beyond the
// paper's ETH tables): the estimated camera centres are aligned to the true
// ones by the least-squares similarity (Umeyama), then each registered image
// gets a position error (in ground-truth units) and a rotation error (degrees).
#pragma once

#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace geodesc {

struct CameraPose {
  Eigen::Matrix3d R_world_to_camera = Eigen::Matrix3d::Identity();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
};

struct CameraError {
  std::string name;
  double position_error = 0;       // ground-truth units (metres for Strecha)
  double rotation_error_deg = 0;
};

struct CameraAccuracy {
  size_t ground_truth_images = 0;
  size_t evaluated_images = 0;     // registered and in the ground truth
  double scale = 1;                // of the aligning similarity
  double median_position_error = 0, mean_position_error = 0, max_position_error = 0;
  double median_rotation_error_deg = 0, mean_rotation_error_deg = 0, max_rotation_error_deg = 0;
  std::vector<CameraError> per_image;
  nlohmann::json ToJson() const;
};

// Images are matched by name. Throws Error if fewer than 3 registered images
// have ground truth (no similarity is defined then).
CameraAccuracy EvaluateCameraAccuracy(const std::map<std::string, CameraPose>& estimated,
                                      const std::map<std::string, CameraPose>& ground_truth);

// The angle of the rotation taking one to the other, in degrees.
double RotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace geodesc
