#include <cstdio>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "eval_commands.h"
#include "evaluation/homography_benchmark.h"
#include "extraction_flags.h"
#include "image/image_io.h"
#include "util/atomic_file.h"
#include "util/line_plot.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace {

// Matching score and recall against the target image (2 = easiest), one line per sequence.
void WritePairPlot(const std::string& path, const std::vector<HomographyPairResult>& results,
                   const std::string& descriptor) {
  std::map<std::string, PlotSeries> ms, recall;
  for (const HomographyPairResult& r : results) {
    for (auto* m : {&ms, &recall}) {
      PlotSeries& s = (*m)[r.sequence];
      s.label = r.sequence + " (" + OxfordChangeType(r.sequence) + ")";
      s.x.push_back(r.target);
      s.y.push_back(100 * (m == &ms ? r.matching_score : r.recall));
    }
  }
  auto values = [](const std::map<std::string, PlotSeries>& m) {
    std::vector<PlotSeries> v;
    v.reserve(m.size());
    for (const auto& [name, s] : m) v.push_back(s);
    return v;
  };
  PlotOptions a{"Oxford img1-imgN, " + descriptor + ": matching score", "target image N", "%", 900, 420, false};
  PlotOptions b{"recall", "target image N", "%", 900, 420, false};
  std::vector<uchar> png;
  cv::imencode(".png", StackPlots({DrawLinePlot(values(ms), a), DrawLinePlot(values(recall), b)}), png);
  WriteFileAtomic(path, png.data(), png.size());
}

}  // namespace

void RegisterEvalHomography(CLI::App* eval) {
  struct Args {
    ExtractionFlags flags;
    std::string data = std::string(GEODESC_SOURCE_DIR) + "/../shared/data/eval/oxford", json, plot;
    HomographyBenchmarkOptions options;
    RatioFlags ratio;
  };
  auto args = std::make_shared<Args>();
  CLI::App* h = eval->add_subcommand("homography", "Oxford pairs img1-imgN: matching score and recall (paper §4.2)");
  args->flags.Add(h);
  h->add_option("--data", args->data, "folder of sequences with img1..6.png and H1toNp.xml")->capture_default_str();
  h->add_option("--json", args->json, "write all figures as JSON");
  h->add_option("--plot", args->plot, "write matching score and recall per pair as PNG");
  h->add_option("--threshold", args->options.threshold_px, "pixel error of a correct match")->capture_default_str();
  args->ratio.Add(h, "ratio test threshold (default: none, as the paper)", false);
  h->callback([args] {
    args->options.ratio = args->ratio.Resolve(0);
    FeatureExtractor extractor(args->flags.ToOptions());
    ProgressBar bar("homography");
    auto describe = [&](const std::string& path) { return extractor.Extract(LoadGrayImage(path, 16, args->flags.max_image_pixels)); };
    std::vector<HomographyPairResult> results = RunHomographyBenchmark(args->data, describe, args->options, bar.callback());
    bar.Finish();
    nlohmann::json summary = SummarizeHomographyBenchmark(results);
    summary["benchmark"] = "homography";
    summary["descriptor"] = args->flags.descriptor;
    summary["quantized"] = args->flags.quantize;
    AddDescriptionTo(extractor.description(), &summary);
    if (args->flags.dims > 0) summary["dims"] = args->flags.dims;
    summary["model"] = "";
    if (extractor.network()) TagModel(extractor.network()->model(), &summary);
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
    if (!args->plot.empty()) WritePairPlot(args->plot, results, args->flags.descriptor);
    if (!args->json.empty()) WriteFileAtomic(args->json, summary.dump(1) + "\n");
  });
}

}  // namespace geodesc::cli
