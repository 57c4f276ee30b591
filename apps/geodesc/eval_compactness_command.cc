#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "eval_commands.h"
#include "evaluation/compactness.h"
#include "extraction_flags.h"
#include "image/image_io.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/line_plot.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;
namespace {

// Images of a folder (recursively), sorted: the default set is every image under eval/.
std::vector<std::string> ImagesUnder(const std::string& dir) {
  std::error_code ec;
  Check(fs::is_directory(dir, ec), dir + ": no such image folder");
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && HasImageExtension(e.path().string())) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  Check(!out.empty(), dir + ": holds no images");
  return out;
}

}  // namespace

void RegisterEvalCompactness(CLI::App* eval) {
  struct Args {
    ExtractionFlags flags;
    std::vector<std::string> images = {std::string(GEODESC_SOURCE_DIR) + "/../shared/data/eval"};
    double threshold = 0.9;
    std::string json, plot;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = eval->add_subcommand(
      "compactness", "Compactness (paper §5.2): PCA explained variance and Compact-Dim of many descriptors");
  args->flags.Add(cmd);
  cmd->add_option("--images", args->images, "image folders (searched recursively)")->capture_default_str();
  cmd->add_option("--threshold", args->threshold, "share of the variance Compact-Dim keeps")->capture_default_str();
  cmd->add_option("--json", args->json, "write all figures as JSON");
  cmd->add_option("--plot", args->plot, "write the cumulative explained variance as PNG");
  cmd->callback([args] {
    std::vector<std::string> images;
    for (const std::string& d : args->images)
      for (std::string& p : ImagesUnder(d)) images.push_back(std::move(p));
    FeatureExtractor extractor(args->flags.ToOptions());
    ProgressBar bar("compactness");
    std::vector<cv::Mat> parts;
    for (size_t i = 0; i < images.size(); ++i) {
      FeatureSet f = extractor.Extract(LoadGrayImage(images[i], 16, args->flags.max_image_pixels));
      if (f.size()) parts.push_back(FloatDescriptors(f));
      bar.Update(i + 1, images.size());
    }
    bar.Finish();
    Check(!parts.empty(), "no keypoints in any image");
    cv::Mat all;
    cv::vconcat(parts, all);
    const std::vector<double> ev = ExplainedVariance(all);
    const std::vector<double> share = CumulativeShare(ev);
    const int dim = CompactDim(ev, args->threshold);
    std::printf("%s%s: %d descriptors from %zu images, Compact-Dim (t = %.2f) = %d of %d\n",
                args->flags.descriptor.c_str(), args->flags.quantize ? " (uint8)" : "", all.rows, images.size(),
                args->threshold, dim, all.cols);
    if (all.rows < 100000)
      std::fprintf(stderr, "note: fewer than 100k descriptors; the estimate is noisier than the paper's\n");
    nlohmann::json j = {{"benchmark", "compactness"}, {"descriptor", args->flags.descriptor},
                        {"quantized", args->flags.quantize}, {"images", images.size()},
                        {"descriptors", all.rows}, {"dimensions", all.cols}, {"threshold", args->threshold},
                        {"compact_dim", dim}, {"explained_variance", ev}, {"cumulative_share", share}};
    if (extractor.network()) TagModel(extractor.network()->model(), &j);
    if (!args->plot.empty()) {
      PlotSeries s{args->flags.descriptor, {}, share};
      for (size_t k = 0; k < share.size(); ++k) s.x.push_back(static_cast<double>(k + 1));
      PlotOptions po;
      po.title = "Cumulative explained variance (" + args->flags.descriptor + "): Compact-Dim " + std::to_string(dim);
      po.x_label = "principal components";
      po.y_label = "share of variance";
      std::vector<uchar> png;
      cv::imencode(".png", DrawLinePlot({s}, po), png);
      WriteFileAtomic(args->plot, png.data(), png.size());
    }
    if (!args->json.empty()) WriteFileAtomic(args->json, j.dump(1) + "\n");
  });
}

}  // namespace geodesc::cli
