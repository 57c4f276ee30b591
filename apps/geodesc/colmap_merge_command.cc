#include <filesystem>
#include <iomanip>
#include <iostream>

#include "colmap/reconstruct.h"
#include "commands.h"
#include "pipeline/colmap_merge.h"
#include "reconstruction_flags.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

void RegisterColmapMerge(CLI::App& app) {
  struct Args {
    ColmapMergeOptions options;
    ReconstructionFlags reconstruction;
    std::string database, reconstruct;
    bool overwrite = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "colmap-merge", "Write one COLMAP database from a directory of .gdf files and the .gdmatches files "
                      "of every match-pairs shard (then run colmap matches_importer and mapper)");
  cmd->add_option("--database", args->database, "COLMAP database to write (.db)")->required();
  cmd->add_option("--images", args->options.images_dir, "image directory (as later given to colmap mapper)")
      ->required();
  cmd->add_option("--features", args->options.features_dir, "directory of .gdf feature files")->required();
  cmd->add_option("--matches", args->options.match_files, ".gdmatches files, one per shard")->required();
  cmd->add_option("--min-matches", args->options.min_matches, "drop pairs with fewer matches")
      ->capture_default_str();
  cmd->add_flag("--single-camera", args->options.single_camera, "all images share one camera");
  cmd->add_flag("--overwrite", args->overwrite, "replace an existing database");
  cmd->add_option("--reconstruct", args->reconstruct,
                  "then run colmap matches_importer + mapper, writing sparse models into this directory");
  args->reconstruction.Add(cmd, false);  // match-pairs did the matching
  cmd->callback([args] {
    const colmap::ReconstructionOptions reconstruction = args->reconstruction.ToOptions();
    std::error_code ec;
    Check(args->overwrite || !fs::exists(args->database, ec),
          args->database + ": exists already (pass --overwrite to replace it)");
    ProgressBar bar("merge");
    args->options.progress = bar.callback();
    ColmapMergeResult r = MergeIntoColmap(args->database, args->options);
    bar.Finish();
    std::cout << std::fixed << std::setprecision(1);  // seconds
    std::cout << "database " << args->database << ": " << r.images << " images, " << r.keypoints << " keypoints, "
              << r.pairs << " pairs, " << r.matches << " matches from " << args->options.match_files.size()
              << " match files (" << r.seconds << " s)\n"
              << "pairs list " << r.pairs_path << std::endl;
    if (args->reconstruct.empty()) return;
    colmap::LargestModel largest = colmap::ReconstructFromDatabase(args->database, r.pairs_path,
                                                                   args->options.images_dir, args->reconstruct,
                                                                   reconstruction);
    std::cout << colmap::DescribeReconstruction(largest, r.images) << std::endl;
  });
}

}  // namespace geodesc::cli
