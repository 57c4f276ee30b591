// Ground-truth cameras of the Strecha multi-view sets (ETH benchmark's
// Fountain, Herzjesu): one `<image>.camera` text file per image, rows
// 1-3 K, row 4 radial distortion (3 numbers), rows 5-7 R (camera-to-world: its columns
// are the camera axes in world coordinates), row 8 the centre C, row 9 the
// image size. World to camera: x_cam = R^T (X - C).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>

namespace geodesc {

struct GroundTruthCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_world_to_camera = Eigen::Matrix3d::Identity();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  int width = 0, height = 0;
};

// Reads one .camera file; throws Error naming the file and the problem.
GroundTruthCamera ReadStrechaCamera(const std::string& path);
// Every `<name>.camera` in `dir`, keyed by image name (the file name without
// ".camera"); throws Error if there is none.
std::map<std::string, GroundTruthCamera> ReadStrechaCameras(const std::string& dir);
// Writes one in the same layout (tests, synthetic scenes).
void WriteStrechaCamera(const GroundTruthCamera& camera, const std::string& path);

}  // namespace geodesc
