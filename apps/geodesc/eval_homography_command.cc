#include <cstdio>
#include <iostream>

#include "eval_commands.h"
#include "evaluation/homography_benchmark.h"
#include "extraction_flags.h"
#include "image/image_io.h"
#include "util/atomic_file.h"
#include "util/progress.h"

namespace geodesc::cli {

void RegisterEvalHomography(CLI::App* eval) {
  struct Args {
    ExtractionFlags flags;
    std::string data = std::string(GEODESC_SOURCE_DIR) + "/../shared/data/eval/oxford", json;
    HomographyBenchmarkOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* h = eval->add_subcommand("homography", "Oxford pairs img1-imgN: matching score and recall (paper §4.2)");
  args->flags.Add(h);
  h->add_option("--data", args->data, "folder of sequences with img1..6.png and H1toNp.xml")->capture_default_str();
  h->add_option("--json", args->json, "write all figures as JSON");
  h->add_option("--threshold", args->options.threshold_px, "pixel error of a correct match")->capture_default_str();
  h->add_option("--ratio", args->options.ratio, "ratio test (default none, as the paper)");
  h->callback([args] {
    FeatureExtractor extractor(args->flags.ToOptions());
    ProgressBar bar("homography");
    auto describe = [&](const std::string& path) { return extractor.Extract(LoadGrayImage(path)); };
    std::vector<HomographyPairResult> results = RunHomographyBenchmark(args->data, describe, args->options, bar.callback());
    bar.Finish();
    nlohmann::json summary = SummarizeHomographyBenchmark(results);
    summary["benchmark"] = "homography";
    summary["descriptor"] = args->flags.descriptor;
    summary["quantized"] = args->flags.quantize;
    summary["model"] = extractor.network() ? extractor.network()->model().id : "";
    if (extractor.network()) summary["model_name"] = extractor.network()->model().card.value("name", std::string());
    summary["threshold_px"] = args->options.threshold_px;
    std::printf("%-10s %-14s %8s %8s\n", "sequence", "change", "MS %", "recall %");
    for (auto& [seq, m] : summary["sequences"].items())
      std::printf("%-10s %-14s %8.1f %8.1f\n", seq.c_str(), OxfordChangeType(seq).c_str(),
                  100 * m["matching_score"].get<double>(), 100 * m["recall"].get<double>());
    for (auto& [type, m] : summary["change_types"].items())
      std::printf("%-25s %8.1f %8.1f\n", type.c_str(), 100 * m["matching_score"].get<double>(),
                  100 * m["recall"].get<double>());
    std::printf("%-25s %8.1f %8.1f\n", "overall", 100 * summary["overall"]["matching_score"].get<double>(),
                100 * summary["overall"]["recall"].get<double>());
    if (!args->json.empty()) WriteFileAtomic(args->json, summary.dump(1) + "\n");
  });
}

}  // namespace geodesc::cli
