#include "evaluation/geometric_consistency.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "evaluation/epipolar_ground_truth.h"
#include "util/error.h"
#include "util/statistics.h"

namespace geodesc {

void GeometricConsistencyOptions::Check() const {
  geodesc::Check(!thresholds_px.empty(), "geometric consistency: at least one threshold");
  for (double t : thresholds_px)
    geodesc::Check(std::isfinite(t) && t > 0, "geometric consistency: thresholds must be positive pixels");
}

namespace {

// A threshold as a JSON key: 4 -> "4", 1.5 -> "1.5".
std::string Key(double px) {
  std::ostringstream o;
  o << px;
  return o.str();
}

}  // namespace

nlohmann::json EpipolarErrors::ToJson() const {
  nlohmann::json above = nlohmann::json::object();
  for (size_t i = 0; i < thresholds_px.size(); ++i) above[Key(thresholds_px[i])] = fraction_above[i];
  return {{"count", count}, {"median_px", median_px}, {"mean_px", mean_px}, {"p90_px", p90_px},
          {"fraction_above_px", above}};
}

nlohmann::json TrackConsistency::ToJson() const {
  nlohmann::json above = nlohmann::json::object();
  for (size_t i = 0; i < observation_pairs.thresholds_px.size(); ++i)
    above[Key(observation_pairs.thresholds_px[i])] = points_above[i];
  return {{"points", points}, {"observation_pairs", observation_pairs.ToJson()}, {"points_above_px", above}};
}

EpipolarErrors SummariseEpipolarErrors(const std::vector<double>& distances_px,
                                       const std::vector<double>& thresholds_px) {
  EpipolarErrors e;
  e.count = distances_px.size();
  e.thresholds_px = thresholds_px;
  e.fraction_above.assign(thresholds_px.size(), 0);
  if (distances_px.empty()) return e;
  std::vector<double> sorted = distances_px;
  std::sort(sorted.begin(), sorted.end());
  e.median_px = Median(sorted);
  e.mean_px = Mean(sorted);
  e.p90_px = sorted[std::min(sorted.size() - 1, static_cast<size_t>(0.9 * static_cast<double>(sorted.size())))];
  for (size_t i = 0; i < thresholds_px.size(); ++i) {
    const auto first_above = std::upper_bound(sorted.begin(), sorted.end(), thresholds_px[i]);
    e.fraction_above[i] = static_cast<double>(sorted.end() - first_above) / static_cast<double>(sorted.size());
  }
  return e;
}

namespace {

void CheckSize(const colmap::Camera& camera, const GroundTruthCamera& truth, const std::string& image) {
  // A ground truth of width 0 carries no size to compare (synthetic scenes may omit it).
  Check(truth.width == 0 || (camera.width == truth.width && camera.height == truth.height),
        image + ": the reconstruction's camera is " + std::to_string(camera.width) + "x" +
            std::to_string(camera.height) + " but the ground truth's " + std::to_string(truth.width) + "x" +
            std::to_string(truth.height) + " (scaled images cannot be compared)");
}

}  // namespace

EpipolarErrors VerifiedMatchConsistency(const colmap::Database& database,
                                        const std::map<std::string, GroundTruthCamera>& ground_truth,
                                        const GeometricConsistencyOptions& options) {
  options.Check();
  std::map<uint32_t, std::string> names;
  std::map<uint32_t, colmap::Camera> cameras;
  for (const colmap::Camera& c : database.ReadCameras()) cameras[c.camera_id] = c;
  for (const colmap::DatabaseImage& image : database.ReadImages()) {
    if (!ground_truth.count(image.name)) continue;
    Check(cameras.count(image.camera_id), database.path() + ": image " + image.name + " has no camera");
    CheckSize(cameras.at(image.camera_id), ground_truth.at(image.name), image.name);
    names[image.image_id] = image.name;
  }
  std::map<uint32_t, Keypoints> keypoints;
  auto keypoints_of = [&](uint32_t id) -> const Keypoints& {
    auto it = keypoints.find(id);
    if (it == keypoints.end()) it = keypoints.emplace(id, database.ReadKeypoints(id)).first;
    return it->second;
  };
  std::vector<double> distances;
  size_t pairs = 0;
  for (const colmap::ImagePairInfo& p : database.ListTwoViewGeometries()) {
    if (p.num_matches == 0 || !names.count(p.image_id1) || !names.count(p.image_id2)) continue;
    ++pairs;
    const colmap::TwoViewGeometry g = database.ReadTwoViewGeometry(p.image_id1, p.image_id2);
    const Eigen::Matrix3d F =
        FundamentalFromCameras(ground_truth.at(names[p.image_id1]), ground_truth.at(names[p.image_id2]));
    const Keypoints& a = keypoints_of(p.image_id1);
    const Keypoints& b = keypoints_of(p.image_id2);
    for (const colmap::FeatureMatch& m : g.inlier_matches) {
      Check(m[0] < a.size() && m[1] < b.size(), database.path() + ": a verified match refers to a missing keypoint");
      distances.push_back(SymmetricEpipolarDistance(F, {a[m[0]].x, a[m[0]].y}, {b[m[1]].x, b[m[1]].y}));
    }
  }
  Check(pairs > 0, database.path() + ": no verified image pair has ground truth");
  return SummariseEpipolarErrors(distances, options.thresholds_px);
}

TrackConsistency ModelTrackConsistency(const colmap::SparseModel& model,
                                       const std::map<std::string, GroundTruthCamera>& ground_truth,
                                       const GeometricConsistencyOptions& options) {
  options.Check();
  for (const auto& [id, image] : model.images)
    if (ground_truth.count(image.name)) CheckSize(model.cameras.at(image.camera_id), ground_truth.at(image.name), image.name);
  // F of each ordered image pair, computed once.
  std::map<std::pair<uint32_t, uint32_t>, Eigen::Matrix3d> fundamentals;
  auto fundamental = [&](uint32_t a, uint32_t b) -> const Eigen::Matrix3d& {
    auto it = fundamentals.find({a, b});
    if (it == fundamentals.end())
      it = fundamentals
               .emplace(std::make_pair(a, b), FundamentalFromCameras(ground_truth.at(model.images.at(a).name),
                                                                     ground_truth.at(model.images.at(b).name)))
               .first;
    return it->second;
  };
  // COLMAP's pixel convention puts the first pixel's centre at 0.5; the
  // ground truth, like the database's keypoints, at 0.
  auto pixel = [&](const colmap::TrackElement& e) -> Eigen::Vector2d {
    return model.images.at(e.image_id).points2D.at(e.point2D_idx).xy - Eigen::Vector2d(0.5, 0.5);
  };
  TrackConsistency t;
  t.points_above.assign(options.thresholds_px.size(), 0);
  std::vector<double> distances;
  for (const auto& [id, point] : model.points3D) {
    std::vector<colmap::TrackElement> seen;
    for (const colmap::TrackElement& e : point.track)
      if (model.images.count(e.image_id) && ground_truth.count(model.images.at(e.image_id).name)) seen.push_back(e);
    if (seen.size() < 2) continue;
    ++t.points;
    double worst = 0;
    for (size_t i = 0; i < seen.size(); ++i)
      for (size_t j = i + 1; j < seen.size(); ++j) {
        if (seen[i].image_id == seen[j].image_id) continue;
        const double d = SymmetricEpipolarDistance(fundamental(seen[i].image_id, seen[j].image_id), pixel(seen[i]),
                                                   pixel(seen[j]));
        distances.push_back(d);
        worst = std::max(worst, d);
      }
    for (size_t k = 0; k < options.thresholds_px.size(); ++k) t.points_above[k] += worst > options.thresholds_px[k];
  }
  Check(t.points > 0, "the model has no 3D point seen by two images with ground truth");
  for (double& f : t.points_above) f /= static_cast<double>(t.points);
  t.observation_pairs = SummariseEpipolarErrors(distances, options.thresholds_px);
  return t;
}

}  // namespace geodesc
