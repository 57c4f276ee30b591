#include "pipeline/sfm_benchmark.h"

#include <filesystem>

#include "colmap/colmap_runner.h"
#include "colmap/database.h"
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

namespace {

void CountDatabase(const std::string& path, SfmBenchmarkResult* r) {
  const colmap::Database db = colmap::Database::Open(path, true);
  r->keypoints = static_cast<size_t>(db.NumKeypoints());
  r->matched_pairs = 0;
  r->matches = 0;
  for (const colmap::ImagePairInfo& p : db.ListMatchedPairs()) {
    r->matched_pairs += p.num_matches > 0;
    r->matches += static_cast<size_t>(p.num_matches);
  }
  r->verified_matches = 0;
  for (const colmap::ImagePairInfo& p : db.ListTwoViewGeometries()) r->verified_matches += static_cast<size_t>(p.num_matches);
}

}  // namespace

SfmBenchmarkResult RunSfmBenchmark(const std::string& image_dir, const std::string& work_dir,
                                   const SfmBenchmarkOptions& options) {
  std::error_code ec;
  Check(options.mapping_runs >= 1, "sfm benchmark: at least one mapping run");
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
  // Run k > 1 starts from a copy of the database made before matching (COLMAP's
  // path) or before verification (ours), so that it repeats every random step.
  auto run_database = [&](int run) {
    return run == 1 ? database : (work / ("database-run" + std::to_string(run) + ".db")).string();
  };
  auto copy_for_runs = [&] {
    for (int run = 2; run <= options.mapping_runs; ++run)
      fs::copy_file(database, run_database(run), fs::copy_options::overwrite_existing);
  };
  Timer timer;
  if (options.colmap_sift) {
    options.reconstruction.Check();
    r.method = "colmap-sift";
    colmap::ColmapOptionList extraction = options.colmap_extraction;
    extraction.emplace_back("SiftExtraction.max_num_features", std::to_string(options.colmap_max_features));
    // One camera for all images, for COLMAP's pipeline as for ours (export_options.single_camera).
    if (options.export_options.single_camera) extraction.emplace_back("ImageReader.single_camera", "1");
    runner.FeatureExtractor(database, image_dir, colmap::ColmapArgs(extraction));
    r.features_seconds = timer.Seconds();
    copy_for_runs();
    stage(1);
    timer.Restart();
    runner.ExhaustiveMatcher(database, colmap::ColmapArgs(options.reconstruction.verification));
    r.verification_seconds = timer.Seconds();
  } else {
    ColmapExportResult e = ExportToColmap(database, image_dir, options.export_options);
    r.method = DescriptorKindName(options.export_options.extraction.kind);
    r.images = e.images.size();
    r.model_id = e.model_id;
    r.model_name = e.model_name;
    r.features_seconds = e.extract_seconds;
    r.matching_seconds = e.match_seconds;
    pairs_path = e.pairs_path;
    copy_for_runs();
    stage(1);
  }
  for (int run = 1; run <= options.mapping_runs; ++run) {
    colmap::ReconstructionTimings t;
    const std::string db = run_database(run);
    const std::string out = (work / (run == 1 ? std::string("sparse") : "sparse-run" + std::to_string(run))).string();
    Timer run_timer;
    if (run > 1 && options.colmap_sift)
      colmap::ColmapRunner((fs::path(out) / "logs").string())
          .ExhaustiveMatcher(db, colmap::ColmapArgs(options.reconstruction.verification));
    const double matching = run_timer.Seconds();
    colmap::LargestModel largest =
        colmap::ReconstructFromDatabase(db, pairs_path, image_dir, out, options.reconstruction, &t);
    SfmMappingRun m;
    m.model_dir = largest.dir;
    m.statistics = largest.statistics;
    m.seconds = matching + t.verification + t.mapping + t.refinement;
    if (!options.ground_truth.empty() && largest.model.images.size() >= 3) {
      m.accuracy = EvaluateCameraAccuracy(PosesOf(largest.model), PosesOf(options.ground_truth));
      m.has_accuracy = true;
    }
    if (run == 1) {
      CountDatabase(database, &r);
      r.verification_seconds += t.verification;
      r.mapping_seconds = t.mapping;
      r.refinement_seconds = t.refinement;
    }
    r.runs.push_back(std::move(m));
  }
  stage(2);
  const SfmMappingRun& first = r.runs.front();
  r.model_dir = first.model_dir;
  r.statistics = first.statistics;
  r.has_accuracy = first.has_accuracy;
  r.accuracy = first.accuracy;
  if (r.images == 0) r.images = ListImages(image_dir).size();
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
  j["keypoints"] = keypoints;
  j["matched_pairs"] = matched_pairs;
  j["matches"] = matches;
  j["verified_matches"] = verified_matches;
  if (!model_id.empty()) {
    j["model"] = model_id;
    j["model_name"] = model_name;
  }
  if (has_accuracy) j["camera_accuracy"] = accuracy.ToJson();
  if (runs.size() > 1) {
    nlohmann::json list = nlohmann::json::array();
    for (const SfmMappingRun& m : runs) {
      nlohmann::json e = {{"model_dir", m.model_dir},
                          {"registered_images", m.statistics.num_registered_images},
                          {"sparse_points", m.statistics.num_points3D},
                          {"observations", m.statistics.num_observations},
                          {"mean_track_length", m.statistics.mean_track_length},
                          {"mean_reprojection_error_px", m.statistics.mean_reprojection_error},
                          {"seconds", m.seconds}};
      if (m.has_accuracy)
        e["camera_accuracy"] = {{"median_position_error", m.accuracy.median_position_error},
                                {"median_rotation_error_deg", m.accuracy.median_rotation_error_deg}};
      list.push_back(e);
    }
    j["mapping_runs"] = list;
    j["repeats"] = method == "colmap-sift" ? "matching, verification, mapping" : "verification, mapping";
  }
  return j;
}

}  // namespace geodesc
