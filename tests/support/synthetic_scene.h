// A small multi-view scene with known geometry for end-to-end tests that must
// run without real data: the corner of a room (floor y = 0 and walls x = 0,
// z = 0, each 5 m square) textured with random multi-scale blobs and noise
// (fixed seed, so renders are reproducible), seen by pinhole cameras on a
// horizontal arc looking into the corner. Ray-plane intersection with
// bilinear texture lookup and 2x2 supersampling; 8 views render in well
// under a second.
//
// Cameras follow OpenCV's convention: x_pixel ~ K (R X + t) with the centre
// of the top-left pixel at (0, 0) (add 0.5 for COLMAP's convention).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace geodesc::testing {

struct SyntheticSceneOptions {
  int num_views = 8;
  int width = 640;
  int height = 480;
  double focal = 500;          // pixels
  double arc_degrees = 50;     // total azimuth span of the cameras
  double radius = 3.6;         // horizontal distance of the cameras from the corner, m
  double camera_height = 1.6;  // m
  uint32_t seed = 7;           // texture seed
  int supersampling = 2;       // samples per pixel along each axis
};

struct SyntheticView {
  std::string name;  // "view_00.png", ...
  cv::Mat image;     // CV_8UC1
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // world to camera
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d Center() const { return -R.transpose() * t; }
};

struct SyntheticScene {
  SyntheticSceneOptions options;
  std::vector<SyntheticView> views;
  std::vector<cv::Mat> textures;  // CV_32F, one per plane (floor, wall x = 0, wall z = 0)
};

SyntheticScene RenderRoomCorner(const SyntheticSceneOptions& options = {});

// Writes every view as <dir>/<name> (PNG), creating `dir`.
void WriteSceneImages(const SyntheticScene& scene, const std::string& dir);

// The scene point seen at `pixel` (OpenCV convention) of view `view`, or
// nothing if the ray misses the planes.
std::optional<Eigen::Vector3d> RayCast(const SyntheticScene& scene, int view,
                                       const Eigen::Vector2d& pixel);

}  // namespace geodesc::testing
