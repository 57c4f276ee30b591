#include "sfm/normals.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "synthetic_scene.h"
#include "util/error.h"

namespace geodesc {
namespace {

using testing::LookAtCamera;
using testing::Observe;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Oriented error: a normal flipped away from the cameras counts as ~180 degrees.
double ErrorDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}

TEST(Normals, Sphere) {
  SceneGeometry scene;
  const double radius = 3;
  std::vector<Eigen::Vector3d> dirs = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},   {0, -1, 0},
                                       {0, 0, 1},  {0, 0, -1}, {1, 1, 1},   {-1, 1, 1},
                                       {1, -1, 1}, {-1, -1, 1}, {1, 1, -1}, {-1, -1, -1}};
  for (const auto& d : dirs) scene.cameras.push_back(LookAtCamera(12 * d.normalized(), {0, 0, 0}));
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1), noise(0, 0.005);
  std::vector<Eigen::Vector3d> truth;
  for (int i = 0; i < 2500; ++i) {
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    scene.points.push_back({(radius + noise(rng)) * n, {}});
    Observe(&scene, i, {}, n);
    truth.push_back(n);
  }
  const NormalResult r = EstimateNormals(scene);
  std::vector<double> errors;
  for (size_t i = 0; i < scene.points.size(); ++i) {
    if (scene.points[i].track.empty()) continue;  // orientation undefined
    ASSERT_TRUE(r.valid[i]);
    EXPECT_NEAR(r.normals[i].norm(), 1.0, 1e-9);
    errors.push_back(ErrorDeg(r.normals[i], truth[i]));
  }
  ASSERT_GT(errors.size(), 2000u);
  EXPECT_LT(Median(errors), 5.0);
  std::cerr << "sphere: median normal error " << Median(errors) << " deg\n";
  EXPECT_LT(*std::max_element(errors.begin(), errors.end()), 45.0);  // none flipped
  EXPECT_EQ(r.num_valid, scene.points.size());
}

TEST(Normals, TwoPlanesAtAnAngleWithOutliersMasked) {
  // A roof with a ridge along y: z = -tan(30deg)|x|, seen from above.
  SceneGeometry scene;
  scene.cameras = testing::RingCameras(6, 6, 10);
  const double slope = std::tan(30 / kRadToDeg);
  const Eigen::Vector3d n_pos = Eigen::Vector3d(slope, 0, 1).normalized();   // x > 0
  const Eigen::Vector3d n_neg = Eigen::Vector3d(-slope, 0, 1).normalized();  // x < 0
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-4, 4), up(0.5, 5);
  std::normal_distribution<double> noise(0, 0.005);
  std::vector<Eigen::Vector3d> truth;
  std::vector<bool> keep;
  for (int i = 0; i < 2000; ++i) {
    const double x = u(rng), y = u(rng);
    scene.points.push_back({Eigen::Vector3d(x, y, -slope * std::abs(x) + noise(rng)), {}});
    truth.push_back(x > 0 ? n_pos : n_neg);
    keep.push_back(true);
  }
  for (int i = 0; i < 100; ++i) {  // masked-out outliers scattered above the roof
    scene.points.push_back({Eigen::Vector3d(u(rng), u(rng), up(rng)), {}});
    truth.push_back(Eigen::Vector3d::Zero());
    keep.push_back(false);
  }
  for (int i = 0; i < static_cast<int>(scene.points.size()); ++i) Observe(&scene, i);

  const NormalResult r = EstimateNormals(scene, keep);
  std::vector<double> errors;
  for (size_t i = 0; i < scene.points.size(); ++i) {
    if (!keep[i]) {
      EXPECT_FALSE(r.valid[i]);
      EXPECT_EQ(r.normals[i], Eigen::Vector3d::Zero());
      continue;
    }
    ASSERT_TRUE(r.valid[i]);
    errors.push_back(ErrorDeg(r.normals[i], truth[i]));
  }
  EXPECT_LT(Median(errors), 5.0);
  EXPECT_EQ(r.num_valid, 2000u);
  std::cerr << "roof: median normal error " << Median(errors) << " deg\n";
}

TEST(Normals, OrientedTowardsTheCameras) {
  // A plane seen from below: normals point down.
  SceneGeometry scene;
  scene.cameras.push_back(LookAtCamera({0.5, 0.2, -10}, {0, 0, 0}));
  scene.cameras.push_back(LookAtCamera({4, 0.2, -9}, {0, 0, 0}));
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 300; ++i) {
    scene.points.push_back({Eigen::Vector3d(u(rng), u(rng), 0), {}});
    Observe(&scene, i);
  }
  NormalOptions o;
  o.k = 12;
  const NormalResult r = EstimateNormals(scene, {}, o);
  for (size_t i = 0; i < scene.points.size(); ++i) {
    ASSERT_TRUE(r.valid[i]);
    if (!scene.points[i].track.empty()) {
      EXPECT_NEAR(r.normals[i].z(), -1.0, 1e-9);
    }
    EXPECT_NEAR(r.surface_variation[i], 0.0, 1e-12);
  }
}

TEST(Normals, DegenerateNeighbourhoods) {
  SceneGeometry scene;
  for (int i = 0; i < 10; ++i) scene.points.push_back({Eigen::Vector3d(i, 0, 0), {}});  // a line
  NormalResult r = EstimateNormals(scene);
  EXPECT_EQ(r.num_valid, 0u);
  scene.points.resize(3);  // fewer than min_points
  r = EstimateNormals(scene);
  EXPECT_EQ(r.num_valid, 0u);
  EXPECT_TRUE(EstimateNormals(SceneGeometry{}).normals.empty());
}

TEST(Normals, RejectsBadInput) {
  NormalOptions o;
  o.k = 1;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.min_points = 2;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.min_points = o.k + 2;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.num_threads = -1;
  EXPECT_THROW(o.Check(), Error);
  SceneGeometry scene;
  scene.points.resize(4);
  EXPECT_THROW(EstimateNormals(scene, std::vector<bool>(3, true)), Error);
}

}  // namespace
}  // namespace geodesc
