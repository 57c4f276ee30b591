// geodesc eval consistency: how far a reconstruction's tracks (and, with
// --database, its verified matches) lie from the true epipolar geometry.
#include <cstdio>

#include "colmap/database.h"
#include "colmap/sparse_model.h"
#include "eval_commands.h"
#include "evaluation/geometric_consistency.h"
#include "util/atomic_file.h"

namespace geodesc::cli {

namespace {

void PrintErrors(const char* what, const EpipolarErrors& e) {
  std::printf("%-17s %9zu  median %.2f px  90%% %.2f px", what, e.count, e.median_px, e.p90_px);
  for (size_t i = 0; i < e.thresholds_px.size(); ++i)
    std::printf("  >%g px %.1f%%", e.thresholds_px[i], 100 * e.fraction_above[i]);
  std::printf("\n");
}

}  // namespace

void RegisterEvalConsistency(CLI::App* eval) {
  struct Args {
    std::string model, gt, database, json;
    GeometricConsistencyOptions options;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = eval->add_subcommand(
      "consistency", "Distances of a reconstruction's tracks and verified matches to the true epipolar lines");
  cmd->add_option("--model", a->model, "sparse model folder (e.g. WORK/sparse/0 of eval sfm)")->required();
  cmd->add_option("--gt-cameras", a->gt, "ground-truth cameras (Strecha .camera files, e.g. SCENE/gt_dense_cameras)")
      ->required();
  cmd->add_option("--database", a->database, "also the verified matches of this COLMAP database");
  cmd->add_option("--thresholds", a->options.thresholds_px, "pixel distances whose exceedance is counted")
      ->capture_default_str();
  cmd->add_option("--json", a->json, "write the figures as JSON");
  cmd->callback([a] {
    a->options.Check();
    const auto truth = ReadStrechaCameras(a->gt);
    nlohmann::json j = {{"model", a->model}, {"gt_cameras", a->gt}};
    const TrackConsistency tracks = ModelTrackConsistency(colmap::ReadSparseModel(a->model), truth, a->options);
    j["tracks"] = tracks.ToJson();
    PrintErrors("track pairs", tracks.observation_pairs);
    std::printf("%-17s %9zu ", "points", tracks.points);
    for (size_t i = 0; i < a->options.thresholds_px.size(); ++i)
      std::printf("  with a pair >%g px %.1f%%", a->options.thresholds_px[i], 100 * tracks.points_above[i]);
    std::printf("\n");
    if (!a->database.empty()) {
      const EpipolarErrors verified =
          VerifiedMatchConsistency(colmap::Database::Open(a->database, true), truth, a->options);
      j["database"] = a->database;
      j["verified_matches"] = verified.ToJson();
      PrintErrors("verified matches", verified);
    }
    if (!a->json.empty()) WriteFileAtomic(a->json, j.dump(1) + "\n");
  });
}

}  // namespace geodesc::cli
