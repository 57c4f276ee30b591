#include <filesystem>
#include <iostream>

#include "commands.h"
#include "describe/pipelined_extraction.h"
#include "extraction_flags.h"
#include "features/feature_file.h"
#include "image/image_io.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

void RegisterExtract(CLI::App& app) {
  struct Args {
    ExtractionFlags flags;
    std::string out, images_dir;
    std::vector<std::string> images;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("extract", "Detect keypoints and write one .gdf feature file per image");
  args->flags.Add(cmd);
  cmd->add_option("--out", args->out, "output directory")->required();
  cmd->add_option("--images", args->images_dir, "a directory of images");
  cmd->add_option("images", args->images, "image files");
  cmd->callback([args] {
    std::vector<std::string> images = args->images;
    if (!args->images_dir.empty()) {
      std::vector<std::string> listed = ListImages(args->images_dir);
      images.insert(images.end(), listed.begin(), listed.end());
    }
    Check(!images.empty(), "no images given (pass image files or --images DIR)");
    std::error_code ec;
    fs::create_directories(args->out, ec);
    Check(fs::is_directory(args->out), args->out + ": cannot create output directory");
    FeatureExtractor extractor(args->flags.ToOptions());
    ProgressBar bar("extract");
    size_t total_keypoints = 0;
    // Detection and cropping of image i+1 overlap the network on image i.
    ExtractPipelined(
        extractor, images.size(), [&](size_t i) { return LoadGrayImage(images[i]); },
        [&](size_t i, FeatureSet&& f) {
          total_keypoints += f.size();
          WriteFeatureFile((fs::path(args->out) / (fs::path(images[i]).filename().string() + ".gdf")).string(), f);
          bar.Update(i + 1, images.size());
        });
    bar.Finish();
    std::cout << "wrote " << images.size() << " feature files (" << total_keypoints << " keypoints) to "
              << args->out << std::endl;
  });
}

}  // namespace geodesc::cli
