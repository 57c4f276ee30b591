#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "describe/pca_fitting.h"
#include "extraction_flags.h"
#include "image/image_io.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

namespace {

// True if `path` lies inside `root` (both made canonical where they exist).
bool Inside(const fs::path& path, const fs::path& root) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(path, ec), r = fs::weakly_canonical(root, ec);
  auto pi = p.begin();
  for (auto ri = r.begin(); ri != r.end(); ++ri, ++pi)
    if (pi == p.end() || *pi != *ri) return false;
  return true;
}

}  // namespace

void RegisterTrainPca(CLI::App& app) {
  struct Args {
    ExtractionFlags flags;
    std::vector<std::string> folders;
    std::string out;
    int per_folder = 2;
    PcaFitOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "train-pca", "Fit the compact-descriptor PCA of a GeoDesc model on training-scene images (for --dims)");
  args->flags.Add(cmd, false);
  cmd->add_option("--images", args->folders,
                  "image folders of training scenes (e.g. ../shared/data/train/*/images); never the evaluation data")
      ->required();
  cmd->add_option("--per-folder", args->per_folder, "images taken from each folder, spread over its sorted list (0: all)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--per-image", args->options.per_image, "descriptors kept per image (a random subset)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--max-side", args->options.max_side, "images scaled down to this longer side (0: as they are)")
      ->capture_default_str();
  cmd->add_flag("--whiten", args->options.whiten, "divide each direction by its standard deviation (L2-Net's +)");
  cmd->add_option("--seed", args->options.seed, "seed of the subsets")->capture_default_str();
  cmd->add_option("--out", args->out, "the PCA file (default: the model's path with .pca)");
  cmd->callback([args] {
    Check(args->flags.descriptor == "geodesc", "train-pca fits GeoDesc descriptors (--descriptor geodesc)");
    Check(args->flags.dims == 0, "train-pca fits on the full descriptors: leave --dims out");
    const fs::path eval_root = fs::path(GEODESC_SOURCE_DIR) / ".." / "shared" / "data" / "eval";
    std::vector<std::string> images;
    for (const std::string& folder : args->folders) {
      Check(!Inside(folder, eval_root), folder + ": inside the evaluation data (" + eval_root.lexically_normal().string() +
                                            "); the PCA is fitted on training scenes only");
      std::vector<std::string> list = ListImages(folder);
      const size_t n = list.size(), take = args->per_folder == 0 ? n : std::min(n, static_cast<size_t>(args->per_folder));
      for (size_t k = 0; k < take; ++k) images.push_back(list[(2 * k + 1) * n / (2 * take)]);
    }
    args->options.extraction = args->flags.ToOptions();
    args->options.extraction.quantize = false;
    const std::string model = args->flags.model.empty() ? DefaultModelPath() : args->flags.model;
    const std::string out = args->out.empty() ? DefaultPcaPath(model) : args->out;
    ProgressBar bar("train-pca");
    DescriptorPca pca = FitPcaOnImages(images, args->options, bar.callback());
    bar.Finish();
    WriteDescriptorPca(out, pca);
    double total = 0, d64 = 0, d32 = 0;
    for (size_t k = 0; k < pca.eigenvalues.size(); ++k) {
      total += pca.eigenvalues[k];
      if (k < 64) d64 += pca.eigenvalues[k];
      if (k < 32) d32 += pca.eigenvalues[k];
    }
    std::printf("PCA of model %s: %zu descriptors from %zu images%s; variance kept: 64 dims %.3f, 32 dims %.3f; "
                "written to %s\n",
                pca.model_id.c_str(), pca.samples, pca.images, pca.whiten ? ", whitened" : "", d64 / total,
                d32 / total, out.c_str());
  });
}

}  // namespace geodesc::cli
