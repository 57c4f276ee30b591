// Synthetic scenes with known geometry for the sfm tests: look-at pinhole
// cameras, and points observed by every camera they project into.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "sfm/scene_geometry.h"

namespace geodesc::testing {

// A camera at `centre` looking at `target` (x right, y down, z forward), with
// the principal point in the image centre.
inline ViewCamera LookAtCamera(const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                               double focal = 800, int width = 1000, int height = 800) {
  const Eigen::Vector3d z = (target - centre).normalized();
  Eigen::Vector3d up(0, 0, 1);
  if (std::abs(z.dot(up)) > 0.99) up = Eigen::Vector3d(0, 1, 0);
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);
  ViewCamera cam;
  cam.R.row(0) = x.transpose();
  cam.R.row(1) = y.transpose();
  cam.R.row(2) = z.transpose();
  cam.t = -cam.R * centre;
  cam.K << focal, 0, width / 2.0, 0, focal, height / 2.0, 0, 0, 1;
  cam.width = width;
  cam.height = height;
  return cam;
}

// Projects X; false when it is behind the camera or outside the image.
inline bool Project(const ViewCamera& cam, const Eigen::Vector3d& X, Eigen::Vector2d* xy) {
  const Eigen::Vector3d x = cam.R * X + cam.t;
  if (x.z() <= 1e-9) return false;
  const Eigen::Vector3d h = cam.K * x;
  *xy = h.head<2>() / h.z();
  return xy->x() >= 0 && xy->y() >= 0 && xy->x() < cam.width && xy->y() < cam.height;
}

// Adds an observation of point `index` to every camera in `cameras` (all when
// empty) that it projects into and, when `normal` is non-zero, that sees the
// front of the surface.
inline void Observe(SceneGeometry* scene, int index, const std::vector<int>& cameras = {},
                    const Eigen::Vector3d& normal = Eigen::Vector3d::Zero()) {
  ScenePoint& p = scene->points[index];
  auto try_camera = [&](int c) {
    Eigen::Vector2d xy;
    const ViewCamera& cam = scene->cameras[c];
    if (!Project(cam, p.xyz, &xy)) return;
    if (normal.squaredNorm() > 0 && normal.dot(cam.Centre() - p.xyz) <= 0) return;
    p.track.push_back({c, static_cast<int>(p.track.size()) + 1000 * index, xy});
  };
  if (cameras.empty()) {
    for (int c = 0; c < static_cast<int>(scene->cameras.size()); ++c) try_camera(c);
  } else {
    for (int c : cameras) try_camera(c);
  }
}

// Cameras on rings above the z = 0 plane looking at the origin: a nadir view
// and oblique views between ~40 and ~60 degrees elevation.
inline std::vector<ViewCamera> RingCameras(int count, double radius, double height,
                                           double focal = 800) {
  std::vector<ViewCamera> cams;
  cams.push_back(LookAtCamera({0.3, 0.2, height}, {0, 0, 0}, focal));
  for (int i = 0; i + 1 < count; ++i) {
    const double a = 2 * 3.14159265358979 * i / (count - 1);
    const double r = (i % 2 == 0) ? radius : 0.6 * radius;
    cams.push_back(LookAtCamera({r * std::cos(a), r * std::sin(a), height}, {0, 0, 0}, focal));
  }
  return cams;
}

// ~`count` points on the z = 0 plane in [-half, half]^2 with Gaussian height
// noise, each observed by every camera it projects into.
inline SceneGeometry PlaneScene(int count, double half, double noise, int num_cameras,
                                unsigned seed) {
  SceneGeometry scene;
  scene.cameras = RingCameras(num_cameras, 8.0, 10.0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half, half);
  std::normal_distribution<double> g(0.0, noise);
  for (int i = 0; i < count; ++i) {
    ScenePoint p;
    p.xyz = Eigen::Vector3d(u(rng), u(rng), g(rng));
    scene.points.push_back(p);
    Observe(&scene, i);
  }
  return scene;
}

// A 100 m x 100 m rolling terrain (+-3 m, 5 cm noise) under a 15 x 15 grid
// of nadir-ish cameras at 30 m; each point keeps at most `max_track` random
// observations of the cameras that see it (~5 per point for the default).
inline SceneGeometry TerrainScene(int count, int max_track, unsigned seed) {
  SceneGeometry scene;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-50, 50), jitter(-1, 1);
  std::normal_distribution<double> noise(0, 0.05);
  for (int i = 0; i < 15; ++i) {
    for (int j = 0; j < 15; ++j) {
      const Eigen::Vector3d c(-49 + 7 * i + jitter(rng), -49 + 7 * j + jitter(rng), 30 + jitter(rng));
      const Eigen::Vector3d look(5 * jitter(rng), 5 * jitter(rng), -30);
      scene.cameras.push_back(LookAtCamera(c, c + look, 400, 800, 600));
    }
  }
  scene.points.reserve(count);
  for (int i = 0; i < count; ++i) {
    Eigen::Vector3d p(u(rng), u(rng), 0);
    p.z() = 3 * std::sin(p.x() / 7) * std::cos(p.y() / 9) + noise(rng);
    scene.points.push_back({p, {}});
    Observe(&scene, i);
    std::vector<Observation>& track = scene.points[i].track;
    std::shuffle(track.begin(), track.end(), rng);
    if (static_cast<int>(track.size()) > max_track) track.resize(max_track);
  }
  return scene;
}

}  // namespace geodesc::testing
