#include "sfm/visibility_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "synthetic_scene.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {
namespace {

using testing::Observe;
using testing::PlaneScene;
using testing::Project;

// Adds `count` spurious points floating between the plane and the cameras,
// each seen by exactly two cameras (like a wrong match that still triangulated):
// a point on the line of sight of camera a to a ground location in
// [-extent, extent]^2, part of the way up, and re-observed by a second camera b.
std::vector<int> AddFloaters(SceneGeometry* scene, int count, unsigned seed, double extent = 4.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent), lambda(0.2, 0.8);
  std::uniform_int_distribution<int> cam(0, static_cast<int>(scene->cameras.size()) - 1);
  std::vector<int> planted;
  while (static_cast<int>(planted.size()) < count) {
    const int a = cam(rng), b = cam(rng);
    if (a == b) continue;
    const Eigen::Vector3d ground(u(rng), u(rng), 0.0);
    if ((scene->cameras[a].Centre() - scene->cameras[b].Centre()).norm() > 30) continue;
    const Eigen::Vector3d c = scene->cameras[a].Centre();
    ScenePoint p;
    p.xyz = ground + lambda(rng) * (c - ground);
    Eigen::Vector2d xy;
    if (!Project(scene->cameras[a], p.xyz, &xy) || !Project(scene->cameras[b], p.xyz, &xy)) continue;
    scene->points.push_back(p);
    const int index = static_cast<int>(scene->points.size()) - 1;
    Observe(scene, index, {a, b});
    planted.push_back(index);
  }
  return planted;
}

size_t CountKept(const VisibilityResult& r, size_t begin, size_t end) {
  size_t kept = 0;
  for (size_t i = begin; i < end; ++i) kept += r.keep[i];
  return kept;
}

TEST(VisibilityFilter, RemovesFloatingPointsAndKeepsThePlane) {
  SceneGeometry scene = PlaneScene(2000, 5.0, 0.01, 8, 7);
  const size_t plane_points = scene.points.size();
  const std::vector<int> planted = AddFloaters(&scene, 30, 11);

  Timer timer;
  const VisibilityResult r = FilterByVisibility(scene);
  const double seconds = timer.Seconds();
  ASSERT_EQ(r.keep.size(), scene.points.size());
  ASSERT_EQ(r.votes.size(), scene.points.size());

  for (int i : planted) {
    EXPECT_FALSE(r.keep[i]) << "planted point " << i << " votes " << r.votes[i];
  }
  const size_t kept_plane = CountKept(r, 0, plane_points);
  EXPECT_GE(kept_plane, 0.95 * plane_points);
  EXPECT_EQ(r.stats.points_before, scene.points.size());
  EXPECT_EQ(r.stats.points_after, kept_plane + CountKept(r, plane_points, scene.points.size()));
  EXPECT_NEAR(r.stats.fraction_discarded,
              1.0 - static_cast<double>(r.stats.points_after) / scene.points.size(), 1e-12);
  EXPECT_FALSE(r.stats.degenerate);
  EXPECT_EQ(r.stats.rays_aborted, 0u);
  RecordProperty("seconds", std::to_string(seconds));
  std::cerr << "plane+floaters: kept " << kept_plane << "/" << plane_points << " plane points, "
            << r.stats.rays << " rays, " << r.stats.cells_visited << " cells, " << seconds
            << " s\n";
}

TEST(VisibilityFilter, KeepsACleanPlane) {
  const SceneGeometry scene = PlaneScene(2000, 5.0, 0.01, 8, 3);
  const VisibilityResult r = FilterByVisibility(scene);
  EXPECT_GE(r.stats.points_after, 0.95 * scene.points.size());
  EXPECT_LT(r.stats.fraction_discarded, 0.05);
}

TEST(VisibilityFilter, KeepsACleanRoom) {
  // Cameras inside a room at eye height: rays cross the whole triangulation,
  // the walls' points have surface neighbours at every angle, and the floor is
  // seen at grazing angles (down to a few degrees).
  SceneGeometry scene;
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * 3.14159265358979 * i / 12;
    scene.cameras.push_back(testing::LookAtCamera(
        {1.5 * std::cos(a), 1.5 * std::sin(a), 1.5 + 0.2 * (i % 3)},
        {6 * std::cos(a + 0.3), 6 * std::sin(a + 0.3), 0.5 * (i % 2)}, 500));
  }
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-5, 5), height(0, 3);
  std::normal_distribution<double> g(0, 0.01);
  for (int i = 0; i < 5000; ++i) {
    Eigen::Vector3d p(u(rng), u(rng), height(rng));
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    const int wall = i % 5;
    const double s = wall % 2 == 0 ? 5.0 : -5.0;
    if (wall < 2) {
      p.x() = s + g(rng);
      n.x() = -s;
    } else if (wall < 4) {
      p.y() = s + g(rng);
      n.y() = -s;
    } else {
      p.z() = g(rng);
      n.z() = 1;
    }
    scene.points.push_back({p, {}});
    Observe(&scene, i, {}, n);
  }
  const VisibilityResult r = FilterByVisibility(scene);
  EXPECT_GE(r.stats.points_after, 0.98 * scene.points.size());
  EXPECT_EQ(r.stats.rays_aborted, 0u);
  std::cerr << "room: discarded " << 100 * r.stats.fraction_discarded << "%\n";
}

// The scale the filter is meant for: 100k points, 500k observations, plus
// 1000 planted floaters. The time is printed, not asserted: a timed test fails
// on a loaded machine (it did once); speed belongs to benchmark commands.
TEST(VisibilityFilter, HundredThousandPoints) {
  SceneGeometry scene = testing::TerrainScene(100000, 5, 1);
  const size_t terrain_points = scene.points.size();
  const std::vector<int> planted = AddFloaters(&scene, 1000, 3, 45.0);
  size_t observations = 0;
  for (const ScenePoint& p : scene.points) observations += p.track.size();
  ASSERT_GT(observations, 490000u);

  Timer timer;
  const VisibilityResult r = FilterByVisibility(scene);
  const double seconds = timer.Seconds();
  size_t removed = 0;
  for (int i : planted) removed += !r.keep[i];
  const size_t kept_terrain = CountKept(r, 0, terrain_points);
  EXPECT_GE(removed, 0.95 * planted.size());
  EXPECT_GE(kept_terrain, 0.99 * terrain_points);
  EXPECT_EQ(r.stats.rays_aborted, 0u);
  std::cerr << "100k terrain: " << observations << " observations, triangulation "
            << r.stats.seconds_triangulation << " s, rays " << r.stats.seconds_rays << " s, total "
            << seconds << " s; " << r.stats.cells_visited << " cells; floaters removed " << removed
            << "/" << planted.size() << ", terrain kept " << kept_terrain << "/" << terrain_points
            << "\n";
}

TEST(VisibilityFilter, DegenerateCloudsKeepEverything) {
  SceneGeometry scene = PlaneScene(50, 5.0, 0.0, 4, 1);  // exactly coplanar
  const VisibilityResult r = FilterByVisibility(scene);
  EXPECT_TRUE(r.stats.degenerate);
  EXPECT_EQ(r.stats.points_after, scene.points.size());

  SceneGeometry empty;
  const VisibilityResult e = FilterByVisibility(empty);
  EXPECT_TRUE(e.keep.empty());
  EXPECT_TRUE(e.stats.degenerate);
}

TEST(VisibilityFilter, DuplicatePointsShareVotes) {
  SceneGeometry scene = PlaneScene(500, 5.0, 0.01, 6, 9);
  AddFloaters(&scene, 3, 2);
  const int last = static_cast<int>(scene.points.size()) - 1;
  scene.points.push_back(scene.points[last]);  // an exact copy of a floater
  const VisibilityResult r = FilterByVisibility(scene);
  EXPECT_EQ(r.stats.duplicate_points, 1u);
  EXPECT_EQ(r.votes[last], r.votes[last + 1]);
  EXPECT_FALSE(r.keep[last + 1]);
}

TEST(VisibilityFilter, ThreadCountDoesNotChangeTheResult) {
  SceneGeometry scene = PlaneScene(1000, 5.0, 0.01, 6, 4);
  AddFloaters(&scene, 10, 8);
  VisibilityOptions one;
  one.num_threads = 1;
  VisibilityOptions two;
  two.num_threads = 2;
  EXPECT_EQ(FilterByVisibility(scene, one).votes, FilterByVisibility(scene, two).votes);
}

TEST(VisibilityFilter, ReportsProgress) {
  const SceneGeometry scene = PlaneScene(300, 5.0, 0.01, 4, 6);
  size_t last_done = 0, last_total = 0;
  FilterByVisibility(scene, {}, [&](size_t done, size_t total) {
    last_done = done;
    last_total = total;
  });
  size_t rays = 0;
  for (const ScenePoint& p : scene.points) rays += p.track.size();
  EXPECT_EQ(last_total, rays);
  EXPECT_EQ(last_done, rays);
}

TEST(VisibilityFilter, ThresholdRule) {
  VisibilityOptions o;
  EXPECT_DOUBLE_EQ(VisibilityVoteThreshold(o, 0), 3.0);
  EXPECT_DOUBLE_EQ(VisibilityVoteThreshold(o, 2), 3.0);
  EXPECT_DOUBLE_EQ(VisibilityVoteThreshold(o, 7), 7.0);
  o.min_votes = 1;
  o.votes_per_observation = 0.5;
  EXPECT_DOUBLE_EQ(VisibilityVoteThreshold(o, 7), 3.5);
}

TEST(VisibilityFilter, RejectsBadInput) {
  VisibilityOptions o;
  EXPECT_NO_THROW(o.Check());
  o.neighbours = 1;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.max_offset = 0;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.behind_margin = -0.1;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.min_relative_depth = -0.1;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.min_votes = -1;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.votes_per_observation = std::nan("");
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.num_threads = -2;
  EXPECT_THROW(o.Check(), Error);
  EXPECT_THROW(FilterByVisibility(SceneGeometry{}, o), Error);

  SceneGeometry scene = PlaneScene(20, 5.0, 0.01, 2, 1);
  scene.points[3].track.push_back({7, 0, {0, 0}});  // no camera 7
  EXPECT_THROW(FilterByVisibility(scene), Error);
  scene = PlaneScene(20, 5.0, 0.01, 2, 1);
  scene.points[2].xyz.x() = std::nan("");
  EXPECT_THROW(FilterByVisibility(scene), Error);
}

}  // namespace
}  // namespace geodesc
