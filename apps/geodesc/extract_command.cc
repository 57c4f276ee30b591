#include <filesystem>
#include <iostream>
#include <optional>

#include "commands.h"
#include "extraction_flags.h"
#include "features/feature_file.h"
#include "features/hloc_feature_file.h"
#include "image/image_io.h"
#include "pipeline/feature_directory.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

void RegisterExtract(CLI::App& app) {
  struct Args {
    ExtractionFlags flags;
    std::string out, images_dir, hloc, shard;
    bool skip_existing = false;
    std::vector<std::string> images;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "extract", "Detect keypoints and write one .gdf feature file per image (and/or an hloc features.h5)");
  args->flags.Add(cmd);
  args->flags.AddViewSynthesis(cmd);
  cmd->add_option("--out", args->out, "output directory of .gdf files");
  cmd->add_option("--hloc", args->hloc,
                  "also (or only) write every image's features into one hloc-layout HDF5 file "
                  "(docs/FILE_FORMATS.md); names are paths relative to --images, else file names");
  cmd->add_option("--images", args->images_dir, "a directory of images");
  cmd->add_option("images", args->images, "image files");
  cmd->add_option("--shard", args->shard,
                  "K/N: only the images i with i % N == K of the sorted list (0 <= K < N), keeping valid "
                  "feature files already in --out; for Slurm job arrays and Dask (README, large collections)");
  cmd->add_flag("--skip-existing", args->skip_existing,
                "keep feature files in --out that are valid and made by the same descriptor and model");
  cmd->callback([args] {
    Check(!args->out.empty() || !args->hloc.empty(), "give --out DIR, --hloc FILE.h5 or both");
    std::vector<std::string> images = args->images, names;
    for (const std::string& p : images) names.push_back(fs::path(p).filename().string());
    if (!args->images_dir.empty()) {
      for (std::string& p : ListImages(args->images_dir)) {
        names.push_back(fs::relative(p, args->images_dir).generic_string());
        images.push_back(std::move(p));
      }
    }
    Check(!images.empty(), "no images given (pass image files or --images DIR)");
    FeatureDirectoryOptions options;
    options.extraction = args->flags.ToOptions();
    options.images = std::move(images);
    options.out_dir = args->out;
    if (!args->shard.empty()) options.shard = ParseShard(args->shard);
    options.skip_existing = args->skip_existing;
    // A failed run must not leave an empty --out behind; a directory that was
    // already there stays.
    std::optional<OutputDirectory> out_dir;
    if (!args->out.empty()) out_dir.emplace(args->out);
    std::unique_ptr<HlocFeatureWriter> hloc;
    if (!args->hloc.empty()) hloc = std::make_unique<HlocFeatureWriter>(args->hloc);
    ProgressBar bar("extract" + (options.shard.whole() ? std::string() : " " + options.shard.ToString()));
    options.progress = bar.callback();
    FeatureDirectoryResult r = ExtractFeatureDirectory(options, hloc.get(), names);
    bar.Finish();
    if (hloc) hloc->Commit();
    if (out_dir) out_dir->Keep();
    std::cout << "extracted " << r.extracted << " images (" << r.keypoints << " keypoints)";
    if (!options.shard.whole()) std::cout << ", shard " << options.shard.ToString() << " of " << r.assigned << " images";
    if (r.kept) std::cout << ", " << r.kept << " kept (valid files already there)";
    if (r.replaced) std::cout << ", " << r.replaced << " damaged or stale files replaced";
    if (!args->out.empty()) std::cout << ", feature files in " << args->out;
    if (hloc) std::cout << ", hloc features " << args->hloc;
    std::cout << std::endl;
  });
}

}  // namespace geodesc::cli
