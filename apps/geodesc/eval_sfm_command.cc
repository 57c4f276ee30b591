#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "colmap/model_view.h"
#include "eval_commands.h"
#include "extraction_flags.h"
#include "reconstruction_flags.h"
#include "matching/pair_matcher.h"
#include "network/model_file.h"
#include "pipeline/sfm_benchmark.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

void RegisterEvalSfm(CLI::App* eval) {
  struct Args {
    ExtractionFlags flags;
    ReconstructionFlags reconstruction;
    std::vector<std::string> colmap_extraction;
    std::string images, work, gt, json, plot, label;
    RatioFlags ratio;
    bool colmap_sift = false, no_gt = false, default_ratio = false, single_camera = false, no_mutual = false;
    int mapping_runs = 1;
  };
  auto args = std::make_shared<Args>();
  args->flags.frames = FrameMethodName(SfmBenchmarkOptions{}.export_options.extraction.frames.method);
  CLI::App* cmd = eval->add_subcommand(
      "sfm", "ETH SfM benchmark (paper §4.3): match, colmap mapper, model statistics and camera accuracy");
  args->flags.Add(cmd);  // --quantize: match the uint8 descriptors (de-quantised) that go into the database
  cmd->add_option("--images", args->images,
                  "image folder, or a scene folder holding images/ (and gt_dense_cameras/)")->required();
  cmd->add_option("--work", args->work, "working folder: database.db, sparse/, logs/ (must be new)")->required();
  cmd->add_option("--gt", args->gt, "ground-truth .camera folder (default: the scene's gt_dense_cameras/ if any)");
  cmd->add_flag("--no-gt", args->no_gt, "skip camera accuracy");
  cmd->add_flag("--single-camera", args->single_camera,
                "all images share one camera (our database; with --colmap-sift, ImageReader.single_camera)");
  args->ratio.Add(cmd, "ratio test threshold (default: none, mutual nearest neighbours, as the paper)", false);
  cmd->add_flag("--default-ratio", args->default_ratio,
                "the descriptor's own ratio test: the GeoDesc model's calibrated ratio (0.89 without one), 0.8 for "
                "the others (what colmap-export uses)");
  cmd->add_flag("--no-mutual", args->no_mutual,
                "keep a's nearest neighbour in b without asking that a be b's too (the ratio test alone)");
  cmd->add_flag("--colmap-sift", args->colmap_sift,
                "baseline: COLMAP's own SIFT feature_extractor + exhaustive_matcher instead of our features");
  args->reconstruction.pair_verification.gate = false;  // the paper's protocol: COLMAP's verification alone
  args->reconstruction.Add(cmd);
  cmd->add_option("--mapping-runs", args->mapping_runs,
                  "verify and map this many times from the same features (COLMAP's RANSAC and mapper are not "
                  "deterministic; its own pipeline repeats its matching too) and report each run")->check(CLI::Range(1, 20))->capture_default_str();
  cmd->add_option("--colmap-extraction-option", args->colmap_extraction,
                  "with --colmap-sift: a COLMAP feature_extractor option, SiftExtraction.NAME=VALUE (repeatable; "
                  "e.g. SiftExtraction.estimate_affine_shape=1)");
  cmd->add_option("--json", args->json, "write all figures as JSON");
  cmd->add_option("--label", args->label, "a name for this configuration, kept in the JSON (report tables use it)");
  cmd->add_option("--plot", args->plot, "write a picture of the largest model (points and cameras) as PNG");
  cmd->callback([args] {
    std::error_code ec;
    fs::path images = args->images, scene = fs::path(args->images).parent_path();
    if (fs::is_directory(images / "images", ec)) {
      scene = images;
      images /= "images";
    }
    std::string gt = args->gt;
    if (gt.empty() && !args->no_gt && fs::is_directory(scene / "gt_dense_cameras", ec))
      gt = (scene / "gt_dense_cameras").string();

    SfmBenchmarkOptions options;
    options.export_options.extraction = args->flags.ToOptions();
    Check(!(args->default_ratio && args->ratio.given->count() > 0), "--ratio and --default-ratio: give one of them");
    options.export_options.matching.ratio =
        args->default_ratio ? DefaultMatchingRatio(options.export_options.extraction) : args->ratio.Resolve(0);
    options.export_options.matching.neighbour_search = args->flags.MatchingSearch();
    options.export_options.matching.mutual = !args->no_mutual;
    options.colmap_sift = args->colmap_sift;
    options.export_options.single_camera = args->single_camera;
    options.colmap_max_features = args->flags.max_keypoints;
    options.reconstruction = args->reconstruction.ToOptions();
    // Ours maps as `geodesc reconstruct` does (every group of 3+ photos keeps its model); COLMAP's
    // own pipeline keeps COLMAP's default.
    options.reconstruction.keep_small_models = !args->colmap_sift;
    options.mapping_runs = args->mapping_runs;
    args->reconstruction.ApplyMatching(&options.export_options);
    for (const std::string& o : args->colmap_extraction) options.colmap_extraction.push_back(colmap::ParseColmapOption(o));
    colmap::CheckColmapOptions(options.colmap_extraction, "SiftExtraction");
    if (!args->no_gt && !gt.empty()) options.ground_truth = ReadStrechaCameras(gt);
    ProgressBar extract_bar("extract"), match_bar("match  ");
    options.export_options.extract_progress = extract_bar.callback();
    options.export_options.match_progress = [&](size_t d, size_t t) {
      extract_bar.Finish();
      match_bar.Update(d, t);
    };
    options.stage_progress = [&](size_t done, size_t) {
      extract_bar.Finish();
      match_bar.Finish();
      static const char* next[] = {"", "geometric verification + mapping (colmap)", "done"};
      std::fprintf(stderr, "sfm: %s\n", next[done]);
    };
    SfmBenchmarkResult r = RunSfmBenchmark(images.string(), args->work, options);
    nlohmann::json j = r.ToJson();
    j["scene"] = scene.filename().string();
    j["ratio"] = args->colmap_sift ? 0.0f : options.export_options.matching.ratio;
    j["max_keypoints"] = args->flags.max_keypoints;
    j["quantized"] = args->flags.quantize && !args->colmap_sift;
    j["single_camera"] = args->single_camera;
    j["mutual"] = !args->no_mutual;
    if (args->flags.dims > 0) j["dims"] = args->flags.dims;
    // What the row changed: everything that is not a default is in the record.
    j["contrast_threshold"] = args->flags.contrast_threshold;
    j["keep_by"] = args->flags.keep_by;
    AddDescriptionTo(args->colmap_sift ? DescriptionSettings{} : DescriptionOf(args->flags.ToOptions()), &j);
    j["verification_options"] = args->reconstruction.verification;
    j["mapper_options"] = args->reconstruction.mapper;
    j["colmap_extraction_options"] = args->colmap_extraction;
    j["refine"] = args->reconstruction.refine;
    j["keep_small_models"] = options.reconstruction.keep_small_models;
    const PairVerificationFlags& pv = args->reconstruction.pair_verification;
    j["guided"] = pv.guided;
    j["pair_gate"] = pv.gate;
    if (pv.gate) {
      j["pair_gate_min_inlier_ratio"] = pv.gate_min_inlier_ratio;
      j["pair_gate_min_inliers"] = pv.gate_min_inliers;
      j["pair_gate_estimator"] = pv.gate_estimator;
    }
    j["descriptor"] = r.method;
    if (!args->label.empty()) j["label"] = args->label;
    const colmap::ModelStatistics& s = r.statistics;
    std::printf("%-12s %-12s %9s %9s %12s %8s %8s\n", "scene", "method", "images", "points", "observations",
                "track", "reproj");
    std::printf("%-12s %-12s %4zu/%-4zu %9zu %12zu %8.2f %8.3f\n", scene.filename().c_str(), r.method.c_str(),
                s.num_registered_images, r.images, s.num_points3D, s.num_observations, s.mean_track_length,
                s.mean_reprojection_error);
    for (size_t k = 1; k < r.runs.size(); ++k) {
      const colmap::ModelStatistics& rs = r.runs[k].statistics;
      std::printf("%-12s %-12s %4zu/%-4zu %9zu %12zu %8.2f %8.3f  (run %zu)\n", scene.filename().c_str(),
                  r.method.c_str(), rs.num_registered_images, r.images, rs.num_points3D, rs.num_observations,
                  rs.mean_track_length, rs.mean_reprojection_error, k + 1);
    }
    if (r.has_accuracy)
      std::printf("camera accuracy (%zu of %zu ground-truth images): median position error %.4f, median "
                  "rotation error %.3f deg\n",
                  r.accuracy.evaluated_images, r.accuracy.ground_truth_images, r.accuracy.median_position_error,
                  r.accuracy.median_rotation_error_deg);
    if (!args->plot.empty()) {
      std::vector<uchar> png;
      cv::imencode(".png", colmap::DrawModelView(colmap::ReadSparseModel(r.model_dir), 900,
                                                 scene.filename().string() + ", " + r.method), png);
      WriteFileAtomic(args->plot, png.data(), png.size());
    }
    if (!args->json.empty()) WriteFileAtomic(args->json, j.dump(1) + "\n");
  });
}

}  // namespace geodesc::cli
