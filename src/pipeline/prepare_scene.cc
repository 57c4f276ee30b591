#include "pipeline/prepare_scene.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>

#include "colmap/colmap_runner.h"
#include "colmap/database.h"
#include "colmap/model_statistics.h"
#include "colmap/sparse_model.h"
#include "dataset/match_set_sheet.h"
#include "dataset/scene_dataset.h"
#include "features/patch_sampler.h"
#include "image/image_io.h"
#include "image/scale_space.h"
#include "matching/match_visualization.h"
#include "network/model_file.h"
#include "pipeline/colmap_export.h"
#include "sfm/match_sets.h"
#include "sfm/normals.h"
#include "sfm/plane_jacobian.h"
#include "sfm/visibility_filter.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {
namespace fs = std::filesystem;

void PrepareOptions::Check() const {
  geodesc::Check(!images.empty() && !work.empty(), "prepare: --images and --work are required");
  geodesc::Check(window_k >= 0 && max_reprojection_px > 0, "prepare: invalid window or reprojection threshold");
  geodesc::Check(level_blur > 0 && level_blur <= 4, "prepare: --level-blur must be in (0, 4]");
  // Even: the keypoint on a pixel centre, as in the 32x32 patch.
  geodesc::Check(crop_size == 0 || (crop_size >= 32 && crop_size <= 256 && crop_size % 2 == 0),
                 "prepare: --crop-size must be 0 or even in [32, 256], got " + std::to_string(crop_size));
  geodesc::Check(std::isfinite(crop_span) && crop_span >= 1 && crop_span <= 4,
                 "prepare: --crop-span must be in [1, 4], got " + std::to_string(crop_span));
  detector.Check();
}

namespace {

// Keypoints of each registered image, indexed like the model's points2D.
struct ModelKeypoints {
  std::map<uint32_t, Keypoints> by_image;
};

// Our own reconstruction: keypoints come from the database we wrote, in the
// order COLMAP indexes points2D.
ModelKeypoints KeypointsFromDatabase(const std::string& db_path, const colmap::SparseModel& model) {
  colmap::Database db = colmap::Database::Open(db_path, true);
  ModelKeypoints out;
  for (const auto& [id, image] : model.images) {
    Keypoints kps = db.ReadKeypoints(id);
    Check(kps.size() == image.points2D.size(), db_path + ": keypoints of " + image.name +
                                                   " do not match the sparse model (another database?)");
    out.by_image[id] = std::move(kps);
  }
  return out;
}

// A given model: tie each observation to our nearest SIFT keypoint (within
// 1.5 px) for its scale and orientation; observations without one are dropped
// (scale 0).
ModelKeypoints KeypointsByDetection(const colmap::SparseModel& model, const std::string& image_dir,
                                    const SiftDetectorOptions& detector) {
  ModelKeypoints out;
  SiftDetectorOptions all = detector;
  all.max_keypoints = -1;
  for (const auto& [id, image] : model.images) {
    std::string path = (fs::path(image_dir) / image.name).string();
    Check(fs::exists(path), path + ": image of the sparse model is missing");
    Keypoints detected = DetectSiftKeypoints(LoadGrayImage(path), all);
    Keypoints kps(image.points2D.size());
    for (size_t i = 0; i < image.points2D.size(); ++i) {
      kps[i].x = static_cast<float>(image.points2D[i].xy.x() - 0.5);
      kps[i].y = static_cast<float>(image.points2D[i].xy.y() - 0.5);
      kps[i].scale = 0;
      float best = 1.5f * 1.5f;
      for (const Keypoint& d : detected) {
        float dx = d.x - kps[i].x, dy = d.y - kps[i].y, d2 = dx * dx + dy * dy;
        if (d2 < best) { best = d2; kps[i].scale = d.scale; kps[i].orientation = d.orientation; }
      }
    }
    out.by_image[id] = std::move(kps);
  }
  return out;
}

// A patch's geometry: its point's plane as this image sees it, through the
// lens's distortion (the scene's pinhole cameras leave it out), and the
// keypoint's frame. The plane stays zero (unknown) where it is not finite
// (no normal, a grazing view).
PatchGeometry PatchGeometryOf(const ViewCamera& view, const colmap::Camera& camera, const Eigen::Vector3d& X,
                              const Eigen::Vector3d& normal, double surface_variation, const Keypoint& kp) {
  PatchGeometry g{};
  g.surface_variation = static_cast<float>(std::clamp(surface_variation, 0.0, 1.0));
  const Eigen::Vector3d x = view.R * X + view.t;
  if (normal.allFinite() && normal.squaredNorm() > 0 && x.z() > 0) {
    // PlaneToImageJacobian is K2 x d(normalised)/d(plane), with K2 the pinhole's
    // focal part: the lens's Jacobian at the point takes K2's place.
    const Eigen::Matrix2d lens = colmap::ProjectionJacobian(camera, x.head<2>() / x.z()) *
                                 view.K.topLeftCorner<2, 2>().inverse();
    const Eigen::Matrix2d J = lens * PlaneToImageJacobian(view, X, TangentBasis(normal));
    if (J.allFinite())
      for (int e = 0; e < 4; ++e) g.plane[e] = static_cast<float>(J(e / 2, e % 2));
  }
  const PatchFrame f = ScaledKeypointFrame(kp);
  g.frame[0] = f.a;
  g.frame[1] = f.b;
  g.frame[2] = f.c;
  g.frame[3] = f.d;
  return g;
}

// The wide crops' blur in keypoint sigmas (WideCropSampler), for patches of `window_k`.
double CropBlur(const PrepareOptions& o, double window_k) {
  PatchSamplerOptions patch;
  patch.window_k = window_k;
  return WideCropSampler(patch, o.crop_size, o.crop_span).level_blur;
}

// Appends the wide crops of `kps` to `out` in blocks: a 64x64 crop is 16 KB
// as floats, and an image has thousands of keypoints.
void AppendWideCrops(const ScaleSpace& ss, const Keypoints& kps, const PatchSamplerOptions& wide,
                     std::vector<uint8_t>* out) {
  constexpr size_t kBlock = 1024;
  const size_t area = static_cast<size_t>(wide.patch_size) * wide.patch_size;
  std::vector<float> raw(std::min(kBlock, kps.size()) * area);
  for (size_t start = 0; start < kps.size(); start += kBlock) {
    const Keypoints part(kps.begin() + start, kps.begin() + std::min(start + kBlock, kps.size()));
    SamplePatches(ss, part, wide, raw.data());
    const std::vector<uint8_t> u8 = PatchesToU8(raw.data(), part.size(), wide.patch_size);
    out->insert(out->end(), u8.begin(), u8.end());
  }
}

}  // namespace

nlohmann::json PrepareScene(const PrepareOptions& options) {
  options.Check();
  auto log = [&](const std::string& m) { if (options.log) options.log(m); };
  Timer total;
  const fs::path work(options.work);
  fs::create_directories(work);
  const std::string name = options.name.empty()
                               ? fs::path(options.images).lexically_normal().parent_path().filename().string()
                               : options.name;
  const double window_k = options.window_k > 0 ? options.window_k : DefaultModelWindowK();
  const double crop_blur = options.crop_size > 0 ? CropBlur(options, window_k) : 0.0;
  const std::string db_path = (work / "database.db").string();
  colmap::SparseModel model;
  ModelKeypoints keypoints;
  nlohmann::json summary = {{"scene", name}, {"images_dir", options.images}, {"window_k", window_k},
                            {"level_blur", options.level_blur}, {"crop_size", options.crop_size},
                            {"crop_span", options.crop_size > 0 ? options.crop_span : 0.0},
                            {"crop_blur", crop_blur}};
  summary["images"] = ListImages(options.images).size();

  if (options.sparse.empty()) {
    colmap::ColmapRunner runner((work / "logs").string());  // a given --sparse model needs no COLMAP
    // 1. Features and matches (skipped when the database exists: it is renamed into place only when complete).
    if (!fs::exists(db_path)) {
      log(name + ": extracting SIFT and matching (" + options.pairs + " pairs)");
      ColmapExportOptions ex;
      ex.extraction.kind = DescriptorKind::kSift;
      ex.extraction.detector = options.detector;
      ex.matching.ratio = 0.8f;
      ex.pairs = options.pairs;
      ColmapExportResult r = ExportToColmap(db_path, options.images, ex);
      log(name + ": " + std::to_string(r.keypoints) + " keypoints, " + std::to_string(r.pairs_written) + " pairs");
    }
    // 2. Verification + mapping; sparse/ appears only when the mapper finished.
    const fs::path sparse_dir = work / "sparse";
    if (!fs::exists(sparse_dir)) {
      const fs::path verified = work / "verified.done";
      if (!fs::exists(verified)) {
        log(name + ": colmap matches_importer");
        runner.MatchesImporter(db_path, db_path + ".pairs.txt");
        WriteFileAtomic(verified.string(), "ok\n");
      }
      const fs::path temp = work / "sparse.tmp";
      fs::remove_all(temp);
      log(name + ": colmap mapper");
      std::vector<std::string> models;
      try {
        models = runner.Mapper(db_path, options.images, temp.string());
      } catch (const Error& e) {
        log(name + ": " + e.what());
      }
      if (models.empty()) {
        // Forward-moving sequences (streets) often lack an initial pair with
        // 100 inliers and a 16-degree angle: retry with COLMAP's init relaxed.
        log(name + ": retrying colmap mapper with a relaxed initialisation");
        fs::remove_all(temp);
        models = runner.Mapper(db_path, options.images, temp.string(),
                               {"--Mapper.init_min_num_inliers", "50", "--Mapper.init_min_tri_angle", "4",
                                "--Mapper.abs_pose_min_num_inliers", "15"});
      }
      Check(!models.empty(), name + ": colmap mapper reconstructed nothing (see " + runner.log_dir() + ")");
      colmap::LargestModel largest = colmap::FindLargestModel(models);
      fs::create_directories(temp / "best");
      colmap::WriteSparseModel(largest.model, (temp / "best").string(), colmap::ModelFormat::kBinary);
      fs::rename(temp, sparse_dir);
    }
    model = colmap::ReadSparseModel((sparse_dir / "best").string());
    keypoints = KeypointsFromDatabase(db_path, model);
  } else {
    model = colmap::ReadSparseModel(options.sparse);
    colmap::ValidateSparseModel(model, options.sparse);
    log(name + ": tying the given model's observations to our SIFT keypoints");
    keypoints = KeypointsByDetection(model, options.images, options.detector);
  }
  colmap::ModelStatistics stats = colmap::ComputeStatistics(model);
  summary["registered_images"] = stats.num_registered_images;
  summary["sfm_points"] = stats.num_points3D;
  summary["sfm_mean_reprojection_px"] = stats.mean_reprojection_error;

  const fs::path dataset_dir = work / "dataset";
  if (!options.force && fs::exists(dataset_dir / "index.bin") && fs::exists(dataset_dir / "summary.json")) {
    log(name + ": dataset already prepared");
    nlohmann::json done = nlohmann::json::parse(ReadFileText((dataset_dir / "summary.json").string()));
    // Patches cut another way are not what was asked for: say so rather than train on them.
    Check(std::abs(done.value("window_k", window_k) - window_k) < 1e-6 &&
              std::abs(done.value("level_blur", 1.0) - options.level_blur) < 1e-9,
          (dataset_dir / "summary.json").string() + ": patches cut with window k " +
              std::to_string(done.value("window_k", 0.0)) + ", level blur " +
              std::to_string(done.value("level_blur", 1.0)) +
              ", not the ones asked for (--force re-cuts them from the same reconstruction)");
    // Wide crops change nothing the descriptor trainer reads: say so, keep the scene.
    if (!done.contains("crop_size"))
      log(name + ": prepared before patch planes and wide crops (index version 1; --force adds them)");
    else if (done.value("crop_size", 0) != options.crop_size ||
             (options.crop_size > 0 && (std::abs(done.value("crop_span", 0.0) - options.crop_span) > 1e-9 ||
                                        std::abs(done.value("crop_blur", options.level_blur) - crop_blur) > 1e-9)))
      log(name + ": wide crops of " + std::to_string(done.value("crop_size", 0)) + " px, span " +
          std::to_string(done.value("crop_span", 0.0)) + ", blur " +
          std::to_string(done.value("crop_blur", options.level_blur)) +
          " sigma, not the ones asked for (--force re-cuts them)");
    return done;
  }

  // 3. Scene geometry with reprojection-filtered observations.
  SceneGeometry scene;
  std::map<uint32_t, int> camera_index;
  std::vector<uint32_t> image_ids;
  for (const auto& [id, image] : model.images) {
    const colmap::Camera& cam = model.cameras.at(image.camera_id);
    ViewCamera vc;
    // OpenCV's pixel convention: the principal point half a pixel from COLMAP's.
    vc.K = colmap::CalibrationMatrix(cam);
    vc.K(0, 2) -= 0.5;
    vc.K(1, 2) -= 0.5;
    vc.R = colmap::QvecToRotation(image.qvec);
    vc.t = image.tvec;
    vc.width = cam.width;
    vc.height = cam.height;
    camera_index[id] = static_cast<int>(scene.cameras.size());
    image_ids.push_back(id);
    scene.cameras.push_back(vc);
  }
  size_t observations_total = 0, observations_dropped = 0;
  for (const auto& [pid, point] : model.points3D) {
    ScenePoint sp;
    sp.xyz = point.xyz;
    for (const colmap::TrackElement& t : point.track) {
      ++observations_total;
      const colmap::Image& image = model.images.at(t.image_id);
      const Keypoint& kp = keypoints.by_image.at(t.image_id).at(t.point2D_idx);
      Eigen::Vector2d proj = colmap::ProjectPoint(model.cameras.at(image.camera_id), image, point.xyz);
      Eigen::Vector2d meas = image.points2D[t.point2D_idx].xy;
      if (!(kp.scale > 0) || !proj.allFinite() || (proj - meas).norm() > options.max_reprojection_px) {
        ++observations_dropped;
        continue;
      }
      sp.track.push_back({camera_index[t.image_id], static_cast<int>(t.point2D_idx), meas - Eigen::Vector2d(0.5, 0.5)});
    }
    if (sp.track.size() >= 2) scene.points.push_back(std::move(sp));
  }
  log(name + ": " + std::to_string(scene.points.size()) + " points; visibility filter");
  VisibilityResult visibility = FilterByVisibility(scene);
  NormalResult normals = EstimateNormals(scene, visibility.keep);
  MatchSetOptions ms_options;
  ms_options.max_image_similarity = options.max_image_similarity;
  ms_options.min_matches = options.min_pair_matches;
  MatchSets sets = BuildMatchSets(scene, visibility.keep, normals.normals, ms_options);

  // 4. Patches: one per observation used by some match set, cropped per image.
  std::vector<std::vector<int>> patch_of(scene.points.size());  // per point, per track entry
  for (size_t p = 0; p < scene.points.size(); ++p) patch_of[p].assign(scene.points[p].track.size(), -1);
  for (const ImagePairMatchSet& pair : sets.pairs)
    for (const PatchCorrespondence& c : pair.matches) {
      patch_of[c.point][c.track_i] = 0;
      patch_of[c.point][c.track_j] = 0;
    }
  SceneDataset dataset;
  dataset.name = name;
  dataset.window_k = window_k;
  dataset.level_blur = options.level_blur;
  dataset.crop_size = options.crop_size;
  dataset.crop_span = options.crop_size > 0 ? options.crop_span : 0;
  std::vector<std::vector<std::pair<int, int>>> per_image(scene.cameras.size());  // (point, track entry)
  std::map<int, uint32_t> dense_point;
  for (size_t p = 0; p < scene.points.size(); ++p)
    for (size_t t = 0; t < scene.points[p].track.size(); ++t)
      if (patch_of[p][t] == 0) per_image[scene.points[p].track[t].image].emplace_back(static_cast<int>(p), static_cast<int>(t));
  std::vector<uint8_t> pixels, crops;
  PatchSamplerOptions sampler;
  sampler.window_k = window_k;
  sampler.level_blur = options.level_blur;
  const PatchSamplerOptions wide = WideCropSampler(sampler, options.crop_size > 0 ? options.crop_size : 32,
                                                   options.crop_span);
  dataset.crop_blur = options.crop_size > 0 ? wide.level_blur : 0;
  // The scale space reaches down to the sharper of the two levels.
  const double finest = options.crop_size > 0 ? std::min(wide.level_blur, sampler.level_blur) : sampler.level_blur;
  for (size_t i = 0; i < scene.cameras.size(); ++i) {
    dataset.images.push_back(model.images.at(image_ids[i]).name);
    if (per_image[i].empty()) continue;
    cv::Mat gray = LoadGrayImage((fs::path(options.images) / model.images.at(image_ids[i]).name).string());
    Keypoints kps;
    for (auto [p, t] : per_image[i]) kps.push_back(keypoints.by_image.at(image_ids[i]).at(scene.points[p].track[t].keypoint));
    ScaleSpace ss(gray, MinScale(kps) * finest, SampledBlur(MaxScale(kps), sampler));
    std::vector<float> raw(kps.size() * 1024);
    SamplePatches(ss, kps, sampler, raw.data());
    std::vector<uint8_t> u8 = PatchesToU8(raw.data(), kps.size(), 32);
    pixels.insert(pixels.end(), u8.begin(), u8.end());
    if (options.crop_size > 0) AppendWideCrops(ss, kps, wide, &crops);
    const colmap::Camera& camera = model.cameras.at(model.images.at(image_ids[i]).camera_id);
    for (size_t k = 0; k < kps.size(); ++k) {
      auto [p, t] = per_image[i][k];
      patch_of[p][t] = static_cast<int>(dataset.records.size());
      if (!dense_point.count(p)) dense_point[p] = static_cast<uint32_t>(dense_point.size());
      dataset.records.push_back({static_cast<uint32_t>(i), dense_point[p], kps[k].x, kps[k].y, kps[k].scale,
                                 kps[k].orientation});
      dataset.geometry.push_back(
          PatchGeometryOf(scene.cameras[i], camera, scene.points[p].xyz, normals.normals[p],
                          normals.surface_variation[p], kps[k]));
    }
  }
  double sum_s_image = 0;
  size_t too_similar = 0, correspondences = 0;
  for (const ImagePairMatchSet& pair : sets.pairs) {
    ImagePairSet out;
    out.image_a = static_cast<uint32_t>(pair.image_i);
    out.image_b = static_cast<uint32_t>(pair.image_j);
    out.s_image = static_cast<float>(pair.image_similarity);
    out.too_similar = pair.too_similar;
    for (const PatchCorrespondence& c : pair.matches)
      out.correspondences.push_back({static_cast<uint32_t>(patch_of[c.point][c.track_i]),
                                     static_cast<uint32_t>(patch_of[c.point][c.track_j]), static_cast<float>(c.s_patch)});
    sum_s_image += pair.image_similarity;
    too_similar += pair.too_similar;
    correspondences += out.correspondences.size();
    dataset.pairs.push_back(std::move(out));
  }
  summary["observations"] = observations_total;
  summary["observations_dropped_reprojection"] = observations_dropped;
  summary["points_before_filter"] = visibility.stats.points_before;
  summary["points_after_filter"] = visibility.stats.points_after;
  summary["fraction_discarded"] = visibility.stats.fraction_discarded;
  summary["points_with_normal"] = normals.num_valid;
  summary["patches"] = dataset.records.size();
  summary["tracks"] = dense_point.size();
  summary["pairs"] = dataset.pairs.size();
  summary["pairs_above_similarity"] = too_similar;
  summary["max_image_similarity"] = options.max_image_similarity;
  summary["mean_s_image"] = dataset.pairs.empty() ? 0.0 : sum_s_image / dataset.pairs.size();
  summary["correspondences"] = correspondences;
  summary["seconds"] = total.Seconds();
  // summary.json is written last: with index.bin it marks the dataset complete
  // (a run killed before that redoes this stage, pictures included).
  dataset.summary = nlohmann::json();
  WriteSceneDataset(dataset_dir.string(), dataset, pixels, crops);

  // 5. Pictures: sample match sets, and kept vs. filtered points in the best-covered image.
  std::mt19937_64 rng(1);
  WriteImageAtomic((dataset_dir / "match_sets.png").string(), MatchSetSheet(dataset, pixels, rng));
  std::vector<int> seen(scene.cameras.size(), 0);
  for (const ScenePoint& p : scene.points) for (const Observation& o : p.track) ++seen[o.image];
  int best = static_cast<int>(std::max_element(seen.begin(), seen.end()) - seen.begin());
  cv::Mat img = LoadGrayImage((fs::path(options.images) / dataset.images[best]).string()), vis;
  cv::cvtColor(img, vis, cv::COLOR_GRAY2BGR);
  size_t kept_here = 0, filtered_here = 0;
  for (size_t p = 0; p < scene.points.size(); ++p)
    for (const Observation& o : scene.points[p].track)
      if (o.image == best) {
        bool keep = visibility.keep[p];
        (keep ? kept_here : filtered_here)++;
        cv::circle(vis, cv::Point(cvRound(o.xy.x()), cvRound(o.xy.y())), keep ? 2 : 4,
                   keep ? cv::Scalar(60, 200, 60) : cv::Scalar(40, 40, 240), keep ? 1 : 2, cv::LINE_AA);
      }
  cv::putText(vis, name + " / " + dataset.images[best] + ": kept " + std::to_string(kept_here) + " (green), filtered " +
                       std::to_string(filtered_here) + " (red)",
              {10, 28}, cv::FONT_HERSHEY_SIMPLEX, std::min(0.8, vis.cols / 1400.0), cv::Scalar(255, 255, 255), 2,
              cv::LINE_AA);
  WriteImageAtomic((dataset_dir / "visibility.png").string(), vis);
  WriteFileAtomic((dataset_dir / "summary.json").string(), summary.dump(2) + "\n");
  return summary;
}

}  // namespace geodesc
