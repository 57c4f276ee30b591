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
//   3. the ray passes V within max_offset * s_V, where s_V is V's sampling
//      scale (mean distance to its nearest neighbours), and
//   4. it passes *behind* V, i.e. on the far side of V's local surface (a
//      plane fitted to V's nearest neighbours, oriented towards the cameras
//      that see V), by at least behind_margin * s_V.
// Why each: condition 1 alone is not enough, because a sparse floating point
// is joined by long thin tetrahedra to a large patch of the surface below it,
// so every ray through them would also vote for the surface points at their
// feet. Condition 3 keeps a ray from voting for points it misses by far more
// than their spacing (V could not have hidden P). Condition 4 is Labatut's
// reasoning: V's own observations say the space in front of V is empty and
// the space just behind it is the occupied side; a ray skimming over the
// surface in front of V (a neighbour of P on the same surface, or a grazing
// view of a floor) agrees with V, a ray through the space behind V does not.
// A floating point is passed by rays on all sides, so about half of the rays
// near it vote. The margin absorbs the noise of the surface.
//
// Rays are walked from P towards C (starting at P's vertex needs no point
// location) and end where they leave the convex hull or reach C. Points behind
// a real surface are not caught: no other ray reaches them, and their own rays
// give the surface points they cross at most a vote or two (below the
// threshold). Labatut's global graph cut would be needed for those.
#pragma once

#include <cstddef>
#include <vector>

#include "sfm/scene_geometry.h"
#include "util/progress.h"

namespace geodesc {

struct VisibilityOptions {
  // Neighbours (besides V) for V's local plane and sampling scale s_V.
  int neighbours = 16;
  // Condition 3: the ray passes within max_offset * s_V of V.
  double max_offset = 1.0;
  // Condition 4: ... and behind V's local surface by at least
  // behind_margin * s_V. Smaller values catch floating points closer to the
  // surface but let surface noise vote: in a clean synthetic 100k-point room
  // seen from eye height, 0 discards 40% of the (grazingly seen) floor, 0.25
  // 0.7%, 0.5 the same 0.7% but misses more floaters near a surface.
  double behind_margin = 0.25;
  // Condition 2: points just in front of P (noise, split tracks of the same
  // feature) are not occluders.
  double min_relative_depth = 0.01;
  // A point is discarded when votes > max(min_votes, votes_per_observation *
  // track length). Each observation is evidence that the point is there and
  // each vote is evidence that its place is empty, so by default it is dropped
  // when the rays through it outnumber its own observations (the balance a
  // Labatut graph cut strikes per vertex); min_votes keeps a couple of chance
  // votes from removing points with short tracks. Points at the same position
  // pool their votes and their track lengths.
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
  double seconds_local_planes = 0;  // neighbours, normals and scales of the vertices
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
