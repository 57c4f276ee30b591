#include <filesystem>
#include <iostream>

#include "commands.h"
#include "describe/pipelined_extraction.h"
#include "extraction_flags.h"
#include "features/feature_file.h"
#include "features/hloc_feature_file.h"
#include "image/image_io.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

void RegisterExtract(CLI::App& app) {
  struct Args {
    ExtractionFlags flags;
    std::string out, images_dir, hloc;
    std::vector<std::string> images;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "extract", "Detect keypoints and write one .gdf feature file per image (and/or an hloc features.h5)");
  args->flags.Add(cmd);
  cmd->add_option("--out", args->out, "output directory of .gdf files");
  cmd->add_option("--hloc", args->hloc,
                  "also (or only) write every image's features into one hloc-layout HDF5 file "
                  "(docs/FILE_FORMATS.md); names are paths relative to --images, else file names");
  cmd->add_option("--images", args->images_dir, "a directory of images");
  cmd->add_option("images", args->images, "image files");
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
    std::error_code ec;
    if (!args->out.empty()) {
      fs::create_directories(args->out, ec);
      Check(fs::is_directory(args->out), args->out + ": cannot create output directory");
    }
    std::unique_ptr<HlocFeatureWriter> hloc;
    if (!args->hloc.empty()) hloc = std::make_unique<HlocFeatureWriter>(args->hloc);
    FeatureExtractor extractor(args->flags.ToOptions());
    ProgressBar bar("extract");
    size_t total_keypoints = 0;
    // Detection and cropping of image i+1 overlap the network on image i.
    ExtractPipelined(
        extractor, images.size(), [&](size_t i) { return LoadGrayImage(images[i]); },
        [&](size_t i, FeatureSet&& f) {
          total_keypoints += f.size();
          if (hloc) hloc->Add(names[i], f);
          if (!args->out.empty())
            WriteFeatureFile((fs::path(args->out) / (fs::path(images[i]).filename().string() + ".gdf")).string(), f);
          bar.Update(i + 1, images.size());
        });
    bar.Finish();
    if (hloc) hloc->Commit();
    std::cout << "extracted " << images.size() << " images (" << total_keypoints << " keypoints)";
    if (!args->out.empty()) std::cout << ", feature files in " << args->out;
    if (hloc) std::cout << ", hloc features " << args->hloc;
    std::cout << std::endl;
  });
}

}  // namespace geodesc::cli
