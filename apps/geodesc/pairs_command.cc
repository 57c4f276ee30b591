#include <iostream>

#include "colmap/colmap_runner.h"
#include "commands.h"
#include "pipeline/retrieval_pairs.h"
#include "util/atomic_file.h"
#include "util/progress.h"

namespace geodesc::cli {

void RegisterPairs(CLI::App& app) {
  struct Args {
    PairSelectionOptions options;
    std::string out;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "pairs", "Choose the image pairs to match from a directory of .gdf files (exhaustive, sequential or by "
               "retrieval) and write them as 'name1 name2' lines for match-pairs / colmap-export --pairs");
  cmd->add_option("--features", args->options.features_dir, "directory of .gdf feature files")->required();
  cmd->add_option("--scheme", args->options.scheme,
                  "exhaustive | sequential:N (each image with the next N) | retrieval:K (each image with its K "
                  "most similar by VLAD)")
      ->capture_default_str();
  cmd->add_option("--codebook", args->options.codebook,
                  "VLAD codebook (.gdv) for retrieval, trained by train-codebook for the features' model");
  cmd->add_option("--out", args->out, "pairs file to write")->required();
  cmd->callback([args] {
    ProgressBar bar("vlad");
    args->options.progress = bar.callback();
    const auto pairs = SelectPairsFromFeatures(args->options);
    bar.Finish();
    const std::string temp = TempPathFor(args->out);
    colmap::WritePairsFile(temp, pairs);
    CommitTempFile(temp, args->out);
    std::cout << pairs.size() << " pairs (" << args->options.scheme << ") in " << args->out << std::endl;
  });
}

}  // namespace geodesc::cli
