// The only translation unit that includes CGAL (slow to compile): keep it so.
#include "sfm/visibility_filter.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <string>
#include <utility>

#include "sfm/kd_tree.h"
#include "sfm/local_plane.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
// Vertex info: the index of the first point at that position (duplicates share
// a vertex).
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<int, Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
using CgalPoint = Kernel::Point_3;
using VertexHandle = Delaunay::Vertex_handle;
using CellHandle = Delaunay::Cell_handle;
using CellIterator = Delaunay::Segment_cell_iterator;

CgalPoint ToCgal(const Eigen::Vector3d& p) { return CgalPoint(p.x(), p.y(), p.z()); }

// What conditions 3-4 need to know about a vertex V: its local surface normal,
// oriented towards the cameras that see V, and the offsets derived from its
// neighbourhood size.
struct VertexFrame {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // Zero(): no side test
  double max_offset_sq = 0;  // (max_offset * spacing)^2
  double behind = 0;         // behind_margin * spacing
};

// The tests of the header for one ray; everything per ray is precomputed so
// that the per-vertex test is a few multiplications.
class RayTest {
 public:
  RayTest(const Eigen::Vector3d& point, const Eigen::Vector3d& centre, double min_relative_depth)
      : apex_(point) {
    const Eigen::Vector3d to_camera = centre - point;
    length_ = to_camera.norm();
    axis_ = to_camera / length_;
    min_along_ = min_relative_depth * length_;
  }
  double length() const { return length_; }

  // Conditions 2-4 for vertex `v`.
  bool Blocks(const CgalPoint& v, const VertexFrame& frame) const {
    const Eigen::Vector3d w(v.x() - apex_.x(), v.y() - apex_.y(), v.z() - apex_.z());
    const double along = w.dot(axis_);  // distance in front of the point
    if (along < min_along_ || along >= length_) return false;
    const Eigen::Vector3d offset = along * axis_ - w;  // from v to the nearest point of the ray
    const double offset_sq = offset.squaredNorm();
    if (offset_sq > frame.max_offset_sq) return false;
    return offset.dot(frame.normal) <= -frame.behind;
  }

 private:
  Eigen::Vector3d apex_, axis_;
  double length_ = 0, min_along_ = 0;
};

struct Triangulation {
  Delaunay delaunay;
  std::vector<VertexHandle> vertex_of_point;  // per input point
  size_t duplicates = 0;
};

void Triangulate(const SceneGeometry& scene, Triangulation* tri) {
  const size_t n = scene.points.size();
  std::vector<std::pair<CgalPoint, int>> input;
  input.reserve(n);
  for (size_t i = 0; i < n; ++i) input.emplace_back(ToCgal(scene.points[i].xyz), static_cast<int>(i));
  // Range insertion spatially sorts first (much faster than point by point);
  // a duplicate position keeps the info of one of its points.
  tri->delaunay.insert(input.begin(), input.end());

  tri->vertex_of_point.assign(n, VertexHandle());
  for (auto v = tri->delaunay.finite_vertices_begin(); v != tri->delaunay.finite_vertices_end(); ++v) {
    tri->vertex_of_point[v->info()] = v;
  }
  // Points whose position was already taken: find the vertex that holds it.
  for (size_t i = 0; i < n; ++i) {
    if (tri->vertex_of_point[i] != VertexHandle()) continue;
    ++tri->duplicates;
    Delaunay::Locate_type lt;
    int li = 0, lj = 0;
    const CellHandle c = tri->delaunay.locate(input[i].first, lt, li, lj);
    Check(lt == Delaunay::VERTEX,
          "FilterByVisibility: point " + std::to_string(i) + " is missing from the triangulation");
    tri->vertex_of_point[i] = c->vertex(li);
  }
}

}  // namespace

void VisibilityOptions::Check() const {
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  geodesc::Check(neighbours >= 2,
                 "visibility filter: neighbours must be >= 2, got " + std::to_string(neighbours));
  geodesc::Check(in(max_offset, 0, 1e6) && max_offset > 0,
                 "visibility filter: max_offset must be > 0, got " + std::to_string(max_offset));
  geodesc::Check(in(behind_margin, 0, 1e6),
                 "visibility filter: behind_margin must be >= 0, got " + std::to_string(behind_margin));
  geodesc::Check(in(min_relative_depth, 0, 1) && min_relative_depth < 1,
                 "visibility filter: min_relative_depth must be in [0, 1), got " +
                     std::to_string(min_relative_depth));
  geodesc::Check(min_votes >= 0,
                 "visibility filter: min_votes must be >= 0, got " + std::to_string(min_votes));
  geodesc::Check(in(votes_per_observation, 0, 1e6),
                 "visibility filter: votes_per_observation must be >= 0, got " +
                     std::to_string(votes_per_observation));
  geodesc::Check(num_threads >= 0,
                 "visibility filter: num_threads must be >= 0, got " + std::to_string(num_threads));
}

double VisibilityVoteThreshold(const VisibilityOptions& options, size_t track_length) {
  return std::max(static_cast<double>(options.min_votes),
                  options.votes_per_observation * static_cast<double>(track_length));
}

VisibilityResult FilterByVisibility(const SceneGeometry& scene, const VisibilityOptions& options,
                                    const ProgressCallback& progress) {
  options.Check();
  CheckSceneGeometry(scene, "FilterByVisibility");

  const size_t n = scene.points.size();
  VisibilityResult result;
  result.votes.assign(n, 0);
  result.keep.assign(n, true);
  VisibilityStats& stats = result.stats;
  stats.points_before = n;
  size_t total_rays = 0;
  for (const ScenePoint& p : scene.points) total_rays += p.track.size();

  Timer timer;
  Triangulation tri;
  Triangulate(scene, &tri);
  stats.duplicate_points = tri.duplicates;
  stats.seconds_triangulation = timer.Seconds();
  const Delaunay& dt = tri.delaunay;

  if (dt.dimension() < 3) {
    stats.degenerate = true;
    stats.points_after = n;
    if (progress) progress(total_rays, total_rays);
    return result;
  }

  std::vector<Eigen::Vector3d> centres(scene.cameras.size());
  for (size_t c = 0; c < centres.size(); ++c) centres[c] = scene.cameras[c].Centre();

  timer.Restart();
  // Votes are counted per vertex (duplicates share one) and copied to points.
  std::vector<int> vertex_votes(n, 0);
  // Per vertex: the local frame of conditions 3-4. The normal is oriented by
  // the sum of unit directions to the cameras that see the vertex (all points
  // at that position); that sum alone stands in when no plane can be fitted.
  std::vector<VertexFrame> frames(n);
  {
    std::vector<Eigen::Vector3d> positions(n);
    for (size_t i = 0; i < n; ++i) positions[i] = scene.points[i].xyz;
    const KdTree3 tree(std::move(positions));
    std::vector<Eigen::Vector3d> view(n, Eigen::Vector3d::Zero());
    for (size_t i = 0; i < n; ++i) {
      Eigen::Vector3d& v = view[tri.vertex_of_point[i]->info()];
      for (const Observation& obs : scene.points[i].track) {
        const Eigen::Vector3d ray = centres[obs.image] - scene.points[i].xyz;
        const double len = ray.norm();
        if (len > 0) v += ray / len;
      }
    }
    const int threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();
#pragma omp parallel num_threads(threads)
    {
      std::vector<std::pair<double, int>> scratch;
#pragma omp for schedule(dynamic, 512)
      for (long long i = 0; i < static_cast<long long>(n); ++i) {
        if (tri.vertex_of_point[i]->info() != i) continue;  // a duplicate
        const LocalPlane plane = FitLocalPlane(tree, scene.points[i].xyz, options.neighbours + 1,
                                               3, &scratch);
        VertexFrame& f = frames[i];
        const double max_offset = options.max_offset * plane.mean_distance;
        f.max_offset_sq = max_offset * max_offset;
        f.behind = options.behind_margin * plane.mean_distance;
        if (plane.valid) {
          f.normal = plane.normal.dot(view[i]) < 0 ? -plane.normal : plane.normal;
        } else if (view[i].squaredNorm() > 0) {
          f.normal = view[i].normalized();
        }
      }
    }
  }

  stats.seconds_local_planes = timer.Seconds();

  // A walk can never cross more cells than exist; the cap only guards against
  // a traverser that fails to terminate on some degenerate configuration.
  const size_t max_cells = dt.number_of_cells() + 1;

  timer.Restart();
  std::atomic<size_t> rays_done{0}, rays_skipped{0}, cells_visited{0}, rays_aborted{0};
  std::mutex error_mutex;
  std::string error;
  const size_t progress_every = 4096;
  const int threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();
#pragma omp parallel num_threads(threads)
  {
    // Vertices already voted for by the current ray (a ray crosses several
    // cells of one vertex but votes once); reused to avoid per-ray allocation.
    std::vector<int> voted;
    voted.reserve(64);
    size_t local_cells = 0;

#pragma omp for schedule(dynamic, 256)
    for (long long pi = 0; pi < static_cast<long long>(n); ++pi) {
      try {
        const ScenePoint& point = scene.points[pi];
        const VertexHandle vp = tri.vertex_of_point[pi];
        for (const Observation& obs : point.track) {
          const Eigen::Vector3d& centre = centres[obs.image];
          const RayTest test(point.xyz, centre, options.min_relative_depth);
          const size_t done = rays_done.fetch_add(1, std::memory_order_relaxed) + 1;
          if (progress && done % progress_every == 0) progress(done, total_rays);
          if (!(test.length() > 0)) {
            rays_skipped.fetch_add(1, std::memory_order_relaxed);
            continue;
          }
          // Walk from the point towards the camera (starting at the vertex
          // needs no point location) and stop on leaving the convex hull: the
          // hull is convex, so the rest of the ray meets no more points.
          voted.clear();
          CellIterator it(&dt, vp, ToCgal(centre));
          const CellIterator end = dt.segment_traverser_cells_end();
          size_t steps = 0;
          for (; it != end; ++it) {
            const CellHandle c = it;
            if (dt.is_infinite(c)) break;
            if (++steps > max_cells) {
              rays_aborted.fetch_add(1, std::memory_order_relaxed);
              break;
            }
            if (c->has_vertex(vp)) continue;  // P's own neighbourhood
            for (int k = 0; k < 4; ++k) {
              const VertexHandle v = c->vertex(k);
              const int id = v->info();
              if (std::find(voted.begin(), voted.end(), id) != voted.end()) continue;
              if (!test.Blocks(v->point(), frames[id])) continue;
              voted.push_back(id);
#pragma omp atomic
              ++vertex_votes[id];
            }
          }
          local_cells += steps;
        }
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = e.what();
      }
    }
    cells_visited.fetch_add(local_cells, std::memory_order_relaxed);
  }
  if (!error.empty()) throw Error("FilterByVisibility: " + error);
  stats.rays = rays_done.load() - rays_skipped.load();
  stats.rays_aborted = rays_aborted.load();
  stats.rays_skipped = rays_skipped.load();
  stats.cells_visited = cells_visited.load();
  stats.seconds_rays = timer.Seconds();

  // Points at one position share their votes and their evidence (observations).
  std::vector<size_t> vertex_track(n, 0);
  for (size_t i = 0; i < n; ++i) {
    vertex_track[tri.vertex_of_point[i]->info()] += scene.points[i].track.size();
  }
  size_t kept = 0;
  for (size_t i = 0; i < n; ++i) {
    const int id = tri.vertex_of_point[i]->info();
    result.votes[i] = vertex_votes[id];
    result.keep[i] = result.votes[i] <= VisibilityVoteThreshold(options, vertex_track[id]);
    kept += result.keep[i];
  }
  stats.points_after = kept;
  stats.fraction_discarded = n > 0 ? 1.0 - static_cast<double>(kept) / static_cast<double>(n) : 0.0;
  if (progress) progress(total_rays, total_rays);
  return result;
}

}  // namespace geodesc
