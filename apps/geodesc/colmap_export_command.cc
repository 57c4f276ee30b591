#include <filesystem>
#include <iostream>

#include "colmap/reconstruct.h"
#include "commands.h"
#include "extraction_flags.h"
#include "matching/pair_matcher.h"
#include "pipeline/colmap_export.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

void RegisterColmapExport(CLI::App& app) {
  struct Args {
    ExtractionFlags flags;
    std::string database, images, pairs = "exhaustive", reconstruct, hloc_features, hloc_matches;
    float ratio = -1;
    bool no_ratio = false, single_camera = false, overwrite = false;
    int min_matches = 15;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "colmap-export", "Extract features, match every pair and write a COLMAP 3.8 database (then optionally map)");
  args->flags.Add(cmd, false);
  args->flags.AddViewSynthesis(cmd);
  cmd->add_option("--database", args->database, "COLMAP database to write (.db)")->required();
  cmd->add_option("--images", args->images, "image directory (as later given to colmap mapper)")->required();
  cmd->add_option("--pairs", args->pairs, "exhaustive | sequential:N | auto | FILE of 'name1 name2' lines")
      ->capture_default_str();
  cmd->add_option("--ratio", args->ratio,
                  "ratio test threshold (default: the GeoDesc model's calibrated ratio, 0.89 for a model "
                  "without one; 0.8 for the others)");
  cmd->add_flag("--no-ratio", args->no_ratio, "mutual nearest neighbours only (the paper's ETH setting)");
  cmd->add_option("--min-matches", args->min_matches, "drop pairs with fewer matches")->capture_default_str();
  cmd->add_flag("--single-camera", args->single_camera, "all images share one camera");
  cmd->add_flag("--overwrite", args->overwrite, "replace an existing database and hloc files");
  cmd->add_option("--hloc-features", args->hloc_features,
                  "also write the features into this hloc-layout HDF5 file (features.h5)");
  cmd->add_option("--hloc-matches", args->hloc_matches,
                  "also write the database's matches into this hloc-layout HDF5 file (matches.h5; its pairs are "
                  "<database>.pairs.txt)");
  cmd->add_option("--reconstruct", args->reconstruct,
                  "then run colmap matches_importer + mapper, writing sparse models into this directory");
  cmd->callback([args] {
    // Refuse before any work: a finished database or hloc file is not replaced by accident.
    for (const std::string& out : {args->database, args->hloc_features, args->hloc_matches}) {
      std::error_code ec;
      Check(out.empty() || args->overwrite || !fs::exists(out, ec),
            out + ": exists already (pass --overwrite to replace it)");
    }
    ColmapExportOptions options;
    options.extraction = args->flags.ToOptions();
    options.extraction.quantize = false;
    options.matching.ratio = args->no_ratio ? 0.0f : (args->ratio > 0 ? args->ratio
                                                                       : DefaultMatchingRatio(options.extraction));
    options.matching.neighbour_search = args->flags.MatchingSearch();
    options.pairs = args->pairs;
    options.single_camera = args->single_camera;
    options.min_matches = args->min_matches;
    options.hloc_features = args->hloc_features;
    options.hloc_matches = args->hloc_matches;
    ProgressBar extract_bar("extract"), match_bar("match  ");
    options.extract_progress = extract_bar.callback();
    options.match_progress = [&](size_t d, size_t t) { extract_bar.Finish(); match_bar.Update(d, t); };
    ColmapExportResult r = ExportToColmap(args->database, args->images, options);
    match_bar.Finish();
    std::cout << "ratio test " << (options.matching.ratio > 0 ? std::to_string(options.matching.ratio) : "off") << "\n";
    std::cout << "database " << args->database << ": " << r.images.size() << " images, " << r.keypoints
              << " keypoints, " << r.pairs_written << "/" << r.pairs_tried << " pairs with >= " << args->min_matches
              << " matches, " << r.matches << " matches (extraction " << r.extract_seconds << " s, matching "
              << r.match_seconds << " s)\n"
              << "pairs list " << r.pairs_path << std::endl;
    if (args->reconstruct.empty()) return;
    colmap::LargestModel largest =
        colmap::ReconstructFromDatabase(args->database, r.pairs_path, args->images, args->reconstruct);
    std::cout << colmap::DescribeReconstruction(largest, r.images.size()) << std::endl;
  });
}

}  // namespace geodesc::cli
