#include <filesystem>
#include <iostream>

#include "commands.h"
#include "extraction_flags.h"
#include "image/image_io.h"
#include "pipeline/retrieval_pairs.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

void RegisterTrainCodebook(CLI::App& app) {
  struct Args {
    ExtractionFlags flags;
    CodebookTrainingOptions options;
    std::vector<std::string> image_dirs;
    std::string out;
    int every = 1;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "train-codebook", "Train the VLAD codebook that `pairs --scheme retrieval:K` needs, on training images "
                        "(never on evaluation data), for one descriptor and model");
  args->flags.Add(cmd, false);
  cmd->add_option("--images", args->image_dirs, "training image directories")->required();
  cmd->add_option("--every", args->every, "use every n-th image of each directory")->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--per-image", args->options.descriptors_per_image, "descriptors of each image (strongest first)")
      ->capture_default_str();
  cmd->add_option("--clusters", args->options.vlad.clusters, "codebook size K")->capture_default_str();
  cmd->add_option("--out", args->out, "codebook file to write (.gdv)")->required();
  cmd->callback([args] {
    for (const std::string& dir : args->image_dirs) {
      std::vector<std::string> images = ListImages(dir);
      for (size_t i = 0; i < images.size(); i += static_cast<size_t>(args->every))
        args->options.images.push_back(images[i]);
    }
    args->options.extraction = args->flags.ToOptions();
    ProgressBar bar("codebook");
    args->options.progress = bar.callback();
    VladCodebook codebook = TrainCodebookOnImages(args->options);
    bar.Finish();
    WriteVladCodebook(args->out, codebook);
    std::cout << "codebook " << args->out << ": " << codebook.clusters() << " centres from "
              << args->options.images.size() << " images of " << args->image_dirs.size() << " directories ("
              << DescriptorKindName(codebook.kind) << (codebook.model_id.empty() ? "" : " " + codebook.model_id)
              << ")" << std::endl;
  });
}

}  // namespace geodesc::cli
