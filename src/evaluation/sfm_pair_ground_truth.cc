#include "evaluation/sfm_pair_ground_truth.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "colmap/camera.h"
#include "evaluation/epipolar_ground_truth.h"
#include "util/error.h"

namespace geodesc {
namespace {

const colmap::Image& ImageOf(const colmap::SparseModel& model, uint32_t id) {
  const auto it = model.images.find(id);
  Check(it != model.images.end(), "SfM ground truth: no image with id " + std::to_string(id));
  return it->second;
}

const colmap::Camera& CameraOf(const colmap::SparseModel& model, const colmap::Image& image) {
  const auto it = model.cameras.find(image.camera_id);
  Check(it != model.cameras.end(), "SfM ground truth: image " + image.name + " has no camera");
  return it->second;
}

// The reconstructed camera as a pinhole one: its focal lengths and principal
// point (COLMAP's pixel convention), no distortion.
GroundTruthCamera PinholeOf(const colmap::Camera& camera, const colmap::Image& image) {
  GroundTruthCamera c;
  c.K = colmap::CalibrationMatrix(camera);
  c.R_world_to_camera = colmap::QvecToRotation(image.qvec);
  c.center = colmap::CameraCenter(image);
  c.width = camera.width;
  c.height = camera.height;
  return c;
}

// Where a keypoint would lie in the undistorted image (COLMAP convention).
Eigen::Vector2d Undistorted(const colmap::Camera& camera, const GroundTruthCamera& pinhole,
                            const Eigen::Vector2d& keypoint) {
  const Eigen::Vector2d n = colmap::PixelToNormalized(camera, keypoint + Eigen::Vector2d(0.5, 0.5));
  const Eigen::Vector3d x = pinhole.K * Eigen::Vector3d(n.x(), n.y(), 1);
  return x.head<2>();
}

}  // namespace

std::vector<SfmPair> SelectSfmPairs(const colmap::SparseModel& model, int count, int min_shared) {
  Check(count >= 1, "SfM pairs: the pair count must be at least 1");
  Check(min_shared >= 1, "SfM pairs: the shared-point minimum must be at least 1");
  std::map<std::pair<uint32_t, uint32_t>, int> shared;
  for (const auto& [id, point] : model.points3D) {
    std::set<uint32_t> images;
    for (const colmap::TrackElement& e : point.track) images.insert(e.image_id);
    for (auto a = images.begin(); a != images.end(); ++a)
      for (auto b = std::next(a); b != images.end(); ++b) ++shared[{*a, *b}];
  }
  std::vector<SfmPair> pairs;
  for (const auto& [ab, n] : shared)
    if (n >= min_shared && model.images.count(ab.first) && model.images.count(ab.second))
      pairs.push_back({ab.first, ab.second, n});
  // Most shared first; ties by ids, so the choice never depends on map order.
  std::sort(pairs.begin(), pairs.end(), [](const SfmPair& x, const SfmPair& y) {
    if (x.shared_points != y.shared_points) return x.shared_points > y.shared_points;
    return std::tie(x.image_a, x.image_b) < std::tie(y.image_a, y.image_b);
  });
  if (static_cast<int>(pairs.size()) <= count) return pairs;
  std::vector<SfmPair> spread;
  for (int k = 0; k < count; ++k) {
    // Evenly over [0, size - 1], both ends included.
    const size_t i = count == 1 ? 0 : static_cast<size_t>(std::llround(double(k) * (pairs.size() - 1) / (count - 1)));
    spread.push_back(pairs[i]);
  }
  return spread;
}

SfmEpipolarJudge::SfmEpipolarJudge(const colmap::SparseModel& model, uint32_t image_a, uint32_t image_b) {
  const colmap::Image& a = ImageOf(model, image_a);
  const colmap::Image& b = ImageOf(model, image_b);
  camera_a_ = CameraOf(model, a);
  camera_b_ = CameraOf(model, b);
  pinhole_a_ = PinholeOf(camera_a_, a);
  pinhole_b_ = PinholeOf(camera_b_, b);
  F_ = FundamentalFromCameras(pinhole_a_, pinhole_b_);
}

double SfmEpipolarJudge::Distance(const Eigen::Vector2d& keypoint_a, const Eigen::Vector2d& keypoint_b) const {
  const Eigen::Vector2d xa = Undistorted(camera_a_, pinhole_a_, keypoint_a);
  const Eigen::Vector2d xb = Undistorted(camera_b_, pinhole_b_, keypoint_b);
  if (!xa.allFinite() || !xb.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  return SymmetricEpipolarDistance(F_, xa, xb);
}

}  // namespace geodesc
