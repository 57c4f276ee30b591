#include "evaluation/camera_accuracy.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "util/error.h"
#include "util/statistics.h"

namespace geodesc {
double RotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a * b.transpose()).trace() - 1) / 2, -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

CameraAccuracy EvaluateCameraAccuracy(const std::map<std::string, CameraPose>& estimated,
                                      const std::map<std::string, CameraPose>& ground_truth) {
  std::vector<std::string> names;
  for (const auto& [name, pose] : estimated)
    if (ground_truth.count(name)) names.push_back(name);
  Check(names.size() >= 3, "camera accuracy needs at least 3 registered images with ground truth, found " +
                               std::to_string(names.size()));
  Eigen::Matrix3Xd src(3, names.size()), dst(3, names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    src.col(i) = estimated.at(names[i]).center;
    dst.col(i) = ground_truth.at(names[i]).center;
  }
  // dst ~ s R src + t; the reconstruction's world is mapped into the ground truth's.
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, true);
  const Eigen::Matrix3d sR = T.topLeftCorner<3, 3>();
  const double s = std::cbrt(sR.determinant());
  const Eigen::Matrix3d R = sR / s;
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();

  CameraAccuracy acc;
  acc.ground_truth_images = ground_truth.size();
  acc.evaluated_images = names.size();
  acc.scale = s;
  std::vector<double> pos, rot;
  for (size_t i = 0; i < names.size(); ++i) {
    const CameraPose& e = estimated.at(names[i]);
    const CameraPose& g = ground_truth.at(names[i]);
    CameraError err;
    err.name = names[i];
    err.position_error = (s * R * e.center + t - g.center).norm();
    // x_cam = R_e (X_e - C_e) with X_e = R^T (X_gt - t) / s: the aligned rotation is R_e R^T.
    err.rotation_error_deg = RotationAngleDeg(e.R_world_to_camera * R.transpose(), g.R_world_to_camera);
    pos.push_back(err.position_error);
    rot.push_back(err.rotation_error_deg);
    acc.per_image.push_back(err);
  }
  acc.median_position_error = Median(pos);
  acc.mean_position_error = Mean(pos);
  acc.max_position_error = *std::max_element(pos.begin(), pos.end());
  acc.median_rotation_error_deg = Median(rot);
  acc.mean_rotation_error_deg = Mean(rot);
  acc.max_rotation_error_deg = *std::max_element(rot.begin(), rot.end());
  return acc;
}

nlohmann::json CameraAccuracy::ToJson() const {
  nlohmann::json per = nlohmann::json::array();
  for (const CameraError& e : per_image)
    per.push_back({{"name", e.name}, {"position_error", e.position_error}, {"rotation_error_deg", e.rotation_error_deg}});
  return {{"ground_truth_images", ground_truth_images},
          {"evaluated_images", evaluated_images},
          {"similarity_scale", scale},
          {"median_position_error", median_position_error},
          {"mean_position_error", mean_position_error},
          {"max_position_error", max_position_error},
          {"median_rotation_error_deg", median_rotation_error_deg},
          {"mean_rotation_error_deg", mean_rotation_error_deg},
          {"max_rotation_error_deg", max_rotation_error_deg},
          {"per_image", per}};
}

}  // namespace geodesc
