#include "pipeline/sfm_benchmark.h"

#include <filesystem>

#include "colmap/colmap_runner.h"
#include "image/image_io.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {
namespace fs = std::filesystem;

std::map<std::string, CameraPose> PosesOf(const colmap::SparseModel& model) {
  std::map<std::string, CameraPose> poses;
  for (const auto& [id, image] : model.images)
    poses[image.name] = {colmap::QvecToRotation(image.qvec), colmap::CameraCenter(image)};
  return poses;
}

std::map<std::string, CameraPose> PosesOf(const std::map<std::string, GroundTruthCamera>& cameras) {
  std::map<std::string, CameraPose> poses;
  for (const auto& [name, c] : cameras) poses[name] = {c.R_world_to_camera, c.center};
  return poses;
}

SfmBenchmarkResult RunSfmBenchmark(const std::string& image_dir, const std::string& work_dir,
                                   const SfmBenchmarkOptions& options) {
  std::error_code ec;
  Check(fs::is_directory(image_dir, ec), image_dir + ": no such image directory");
  const fs::path work(work_dir);
  const std::string database = (work / "database.db").string();
  Check(!fs::exists(database, ec), database + ": exists already (an earlier run): choose another --work or remove it");
  Check(!fs::exists(work / "sparse", ec), (work / "sparse").string() + ": exists already: choose another --work");
  fs::create_directories(work, ec);
  Check(!ec, work_dir + ": cannot create: " + ec.message());
  colmap::ColmapRunner runner((work / "logs").string());
  auto stage = [&](size_t done) {
    if (options.stage_progress) options.stage_progress(done, 2);
  };

  SfmBenchmarkResult r;
  std::string pairs_path;  // empty for COLMAP's own matcher, which verifies as it matches
  Timer timer;
  if (options.colmap_sift) {
    options.reconstruction.Check();
    r.method = "colmap-sift";
    colmap::ColmapOptionList extraction = options.colmap_extraction;
    extraction.emplace_back("SiftExtraction.max_num_features", std::to_string(options.colmap_max_features));
    runner.FeatureExtractor(database, image_dir, colmap::ColmapArgs(extraction));
    r.features_seconds = timer.Seconds();
    stage(1);
    timer.Restart();
    runner.ExhaustiveMatcher(database, colmap::ColmapArgs(options.reconstruction.verification));
    r.verification_seconds = timer.Seconds();
  } else {
    ColmapExportResult e = ExportToColmap(database, image_dir, options.export_options);
    r.method = DescriptorKindName(options.export_options.extraction.kind);
    r.images = e.images.size();
    r.keypoints = e.keypoints;
    r.matched_pairs = e.pairs_written;
    r.matches = e.matches;
    r.model_id = e.model_id;
    r.model_name = e.model_name;
    r.features_seconds = e.extract_seconds;
    r.matching_seconds = e.match_seconds;
    pairs_path = e.pairs_path;
    stage(1);
  }
  colmap::ReconstructionTimings t;
  colmap::LargestModel largest = colmap::ReconstructFromDatabase(database, pairs_path, image_dir,
                                                                 (work / "sparse").string(), options.reconstruction, &t);
  r.verification_seconds += t.verification;
  r.mapping_seconds = t.mapping;
  r.refinement_seconds = t.refinement;
  stage(2);
  r.model_dir = largest.dir;
  r.statistics = largest.statistics;
  if (r.images == 0) r.images = ListImages(image_dir).size();
  if (!options.ground_truth.empty() && largest.model.images.size() >= 3) {
    r.accuracy = EvaluateCameraAccuracy(PosesOf(largest.model), PosesOf(options.ground_truth));
    r.has_accuracy = true;
  }
  return r;
}

nlohmann::json SfmBenchmarkResult::ToJson() const {
  const colmap::ModelStatistics& s = statistics;
  nlohmann::json j = {{"benchmark", "sfm"},
                      {"method", method},
                      {"images", images},
                      {"registered_images", s.num_registered_images},
                      {"sparse_points", s.num_points3D},
                      {"observations", s.num_observations},
                      {"mean_track_length", s.mean_track_length},
                      {"mean_reprojection_error_px", s.mean_reprojection_error},
                      {"model_dir", model_dir},
                      {"seconds", {{"features", features_seconds}, {"matching", matching_seconds},
                                   {"verification", verification_seconds}, {"mapping", mapping_seconds},
                                   {"refinement", refinement_seconds}}}};
  if (method != "colmap-sift") {
    j["keypoints"] = keypoints;
    j["matched_pairs"] = matched_pairs;
    j["matches"] = matches;
  }
  if (!model_id.empty()) {
    j["model"] = model_id;
    j["model_name"] = model_name;
  }
  if (has_accuracy) j["camera_accuracy"] = accuracy.ToJson();
  return j;
}

}  // namespace geodesc
