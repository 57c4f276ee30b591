// geodesc eval retrieval: recall of retrieval pairs against the co-visible
// pairs of SfM models (evaluation/retrieval_benchmark.h).
#include <cstdio>

#include "eval_commands.h"
#include "evaluation/retrieval_benchmark.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {

void RegisterEvalRetrieval(CLI::App* eval) {
  struct Args {
    RetrievalBenchmarkOptions options;
    std::vector<std::string> scenes;
    std::string json;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = eval->add_subcommand(
      "retrieval", "Recall of `pairs --scheme retrieval:K` against the co-visible image pairs of SfM models");
  cmd->add_option("--features", a->options.features_dir,
                  "feature files of the collection, named <scene>__<file>.gdf")->required();
  cmd->add_option("--codebook", a->options.codebook, "VLAD codebook (.gdv)")->required();
  cmd->add_option("--scene", a->scenes, "NAME=SPARSE_MODEL_DIR, one per scene of the collection")->required();
  cmd->add_option("--k", a->options.ks, "neighbours per image")->capture_default_str();
  cmd->add_option("--min-shared", a->options.min_shared_points, "3D points two images share to be co-visible")
      ->capture_default_str();
  cmd->add_option("--json", a->json, "write the figures as JSON");
  cmd->callback([a] {
    for (const std::string& s : a->scenes) {
      const size_t eq = s.find('=');
      Check(eq != std::string::npos && eq > 0, "--scene " + s + ": want NAME=SPARSE_MODEL_DIR");
      a->options.scene_models[s.substr(0, eq)] = s.substr(eq + 1);
    }
    ProgressBar bar("vlad");
    a->options.progress = bar.callback();
    const RetrievalBenchmarkResult r = RunRetrievalBenchmark(a->options);
    bar.Finish();
    std::printf("%zu images of %zu scenes (%zu of scenes without a model, distractors only): %zu co-visible "
                "pairs of %zu\n", r.images, r.scenes, r.images_without_model, r.covisible_pairs, r.exhaustive_pairs);
    std::printf("%6s %10s %12s %10s\n", "k", "pairs", "recall %", "same scene %");
    for (const RetrievalRecall& row : r.rows)
      std::printf("%6d %10zu %12.1f %10.1f\n", row.k, row.pairs, 100 * row.recall, 100 * row.same_scene);
    nlohmann::json j = r.ToJson();
    j["benchmark"] = "retrieval";
    j["min_shared_points"] = a->options.min_shared_points;
    if (!a->json.empty()) WriteFileAtomic(a->json, j.dump(1) + "\n");
  });
}

}  // namespace geodesc::cli
