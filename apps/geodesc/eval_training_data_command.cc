// geodesc eval training-data: measurements of prepared scenes that bear on
// generalisation (training/training_data_statistics.h), with the sharpness of
// an HPatches-format set beside the training patches' for comparison.
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "eval_commands.h"
#include "evaluation/hpatches_dataset.h"
#include "features/patch_sharpness.h"
#include "training/training_data_statistics.h"
#include "util/atomic_file.h"
#include "util/statistics.h"

namespace geodesc::cli {
namespace {

// Sharpness of the first `per_image` patches of every image of every sequence,
// each resized 65 -> 32 as `eval hpatches` does before describing it.
std::pair<double, double> HPatchesSharpness(const std::string& root, size_t per_image) {
  std::vector<double> v;
  for (const std::string& name : ListHPatchesSequences(root)) {
    const HPatchesSequence seq = ReadHPatchesSequence((std::filesystem::path(root) / name).string());
    for (int type = 0; type < static_cast<int>(seq.images.size()); ++type)
      for (size_t k = 0; k < std::min(per_image, seq.size()); ++k) {
        cv::Mat small;
        cv::resize(seq.Patch(type, k), small, cv::Size(32, 32), 0, 0, cv::INTER_LINEAR);
        v.push_back(PatchSharpness(small.ptr<uint8_t>(), 32));
      }
  }
  return {Mean(v), Median(v)};
}

}  // namespace

void RegisterEvalTrainingData(CLI::App* eval) {
  struct Args {
    std::vector<std::string> data;
    std::string hpatches, json;
    TrainingDataStatisticsOptions options;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = eval->add_subcommand(
      "training-data", "Measure prepared scenes: overlapping match-set rows, patch sharpness, where match sets come from");
  cmd->add_option("--data", a->data, "prepared scene directories (geodesc prepare)")->required();
  cmd->add_option("--hpatches", a->hpatches, "an HPatches-format set whose patch sharpness to print beside")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--sets", a->options.sets, "match sets to sample")->capture_default_str();
  cmd->add_option("--set-size", a->options.set_size, "rows per match set")->capture_default_str();
  cmd->add_option("--seed", a->options.seed, "sampling seed")->capture_default_str();
  cmd->add_option("--json", a->json, "write the figures as JSON");
  cmd->callback([a] {
    a->options.Check();
    std::vector<SceneDataset> scenes;
    for (const std::string& dir : a->data) scenes.push_back(ReadSceneDataset(dir, true));
    const TrainingDataStatistics st = MeasureTrainingData(scenes, a->options);
    nlohmann::json j = st.ToJson();
    j["benchmark"] = "training-data";
    j["set_size"] = a->options.set_size;
    std::printf("%zu match-set rows: %.1f %% have another point's anchor within 4 sigma, %.1f %% within 1 sigma\n",
                st.rows, 100 * st.rows_overlapping_4_sigma, 100 * st.rows_overlapping_1_sigma);
    std::printf("patch sharpness (mean squared Laplacian, standardised): training mean %.3f, median %.3f\n",
                st.sharpness_mean, st.sharpness_median);
    if (!a->hpatches.empty()) {
      const auto [mean, median] = HPatchesSharpness(a->hpatches, 300);
      std::printf("                                                     %s mean %.3f, median %.3f\n",
                  std::filesystem::path(a->hpatches).filename().c_str(), mean, median);
      j["hpatches_sharpness"] = {{"data", a->hpatches}, {"mean", mean}, {"median", median}};
    }
    std::printf("%-24s %8s %8s %8s %8s\n", "scene (shares, %)", "patches", "pairs", "sets", "balanced");
    for (const SceneShare& s : st.scenes)
      std::printf("%-24s %8.1f %8.1f %8.1f %8.1f\n", s.name.c_str(), 100 * s.patches, 100 * s.eligible_pairs,
                  100 * s.sets_uniform, 100 * s.sets_balanced);
    if (!a->json.empty()) WriteFileAtomic(a->json, j.dump(1) + "\n");
  });
}

}  // namespace geodesc::cli
