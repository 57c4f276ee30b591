// Visibility filtering of a sparse point cloud (paper §3.2, after Labatut et
// al. 2007): every observation is a line of sight from the camera centre to its
// point, and the space a line of sight crosses must be empty. Points of a 3D
// Delaunay triangulation that lie in that free space conflict with the
// observation and get a vote; points with too many votes are discarded.
//
// A vertex V gets one vote from the ray camera C -> point P when
//   1. the ray crosses a tetrahedron incident to V before it reaches P (cells
//      incident to P itself are not counted: P's own neighbourhood says
//      nothing about P being occluded),
//   2. V lies in front of P: at least min_relative_depth * |CP| closer to the
//      camera than P along the ray, and not beyond the camera,
//   3. V lies inside the cone with apex P around the ray towards C, of half
//      angle cone_half_angle_deg, and
//   4. the ray passes V on the side away from V's own cameras ("behind" V).
// Condition 1 alone is not enough: a sparse floating point is connected by
// long thin tetrahedra to a large patch of the surface below it, so every ray
// through those tetrahedra would also vote for the surface points at their
// feet. Condition 3 separates "V blocks the view of P" from "V is P's
// neighbour on the same surface": seen from P, surface neighbours lie near
// the tangent plane, i.e. (90 - viewing angle) degrees off the ray. Condition
// 4 covers grazing views, where surface neighbours do enter the cone: such a
// ray skims over the surface on the side V is seen from, which V's own
// observations say is empty, so it does not contradict V (Labatut's
// reasoning: the space just behind an observed point is the occupied side).
// A floating point, by contrast, is passed by rays on all sides.
#pragma once

#include <cstddef>
#include <vector>

#include "sfm/scene_geometry.h"
#include "util/progress.h"

namespace geodesc {

struct VisibilityOptions {
  // Neighbours (besides V) for V's local plane and sampling scale s_V.
  int neighbours = 16;
  // Condition 4: the ray passes within max_offset * s_V of V.
  double max_offset = 1.0;
  // Condition 5: ... and behind V's local surface by at least
  // behind_margin * s_V.
  double behind_margin = 0.25;
  // Optional extra condition: V inside the cone with apex P around the ray of
  // this half angle; 0 = off.
  double cone_half_angle_deg = 0.0;
  // Condition 2: points just in front of P (noise, split tracks of the same
  // feature) are not occluders.
  double min_relative_depth = 0.01;
  // A point is discarded when votes > max(min_votes, votes_per_observation *
  // track length). Each observation is evidence that the point is there and
  // each vote is evidence that its place is empty, so by default it is dropped
  // when the rays through it outnumber its own observations (the balance a
  // Labatut graph cut strikes per vertex); min_votes keeps a couple of chance
  // votes from removing points with short tracks.
  int min_votes = 3;
  double votes_per_observation = 1.0;
  // OpenMP threads for the ray walks; 0 = OpenMP's default.
  int num_threads = 0;

  // Throws Error on a value outside its range.
  void Check() const;
};

struct VisibilityStats {
  size_t points_before = 0;
  size_t points_after = 0;
  double fraction_discarded = 0;
  size_t rays = 0;               // observation rays walked
  size_t rays_skipped = 0;       // camera centre on the point (no direction)
  size_t rays_aborted = 0;       // walks cut off by the safety cap (should stay 0)
  size_t duplicate_points = 0;   // points sharing a position with an earlier point
  size_t cells_visited = 0;      // tetrahedra crossed by all rays together
  bool degenerate = false;       // < 4 distinct points or all coplanar: nothing checked
  double seconds_triangulation = 0;
  double seconds_rays = 0;
};

struct VisibilityResult {
  std::vector<int> votes;  // per point
  std::vector<bool> keep;  // per point
  VisibilityStats stats;
};

// The vote threshold of a point with `track_length` observations.
double VisibilityVoteThreshold(const VisibilityOptions& options, size_t track_length);

// Runs the filter on all points of `scene`. `progress` (optional) is called
// with (rays done, rays total), possibly from worker threads. A degenerate
// cloud (fewer than 4 distinct points, or all coplanar) cannot be checked: all
// points are kept and stats.degenerate is set.
VisibilityResult FilterByVisibility(const SceneGeometry& scene,
                                    const VisibilityOptions& options = {},
                                    const ProgressCallback& progress = nullptr);

}  // namespace geodesc
