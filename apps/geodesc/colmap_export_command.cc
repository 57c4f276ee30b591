#include <filesystem>
#include <iomanip>
#include <iostream>

#include "colmap/colmap_runner.h"
#include "colmap/reconstruct.h"
#include "commands.h"
#include "extraction_flags.h"
#include "reconstruction_flags.h"
#include "matching/pair_matcher.h"
#include "pipeline/colmap_export.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

void RegisterColmapExport(CLI::App& app) {
  struct Args {
    ExtractionFlags flags;
    DatabaseFlags database_flags;
    ReconstructionFlags reconstruction;
    std::string database, images, reconstruct, hloc_features, hloc_matches;
    bool overwrite = false;
  };
  auto args = std::make_shared<Args>();
  args->flags.frames = FrameMethodName(ColmapExportOptions{}.extraction.frames.method);
  CLI::App* cmd = app.add_subcommand(
      "colmap-export", "Extract features, match every pair and write a COLMAP 3.8 database (then optionally map)");
  args->flags.Add(cmd, false);
  args->flags.AddViewSynthesis(cmd);
  cmd->add_option("--database", args->database, "COLMAP database to write (.db)")->required();
  cmd->add_option("--images", args->images, "image directory (as later given to colmap mapper)")->required();
  args->database_flags.Add(cmd);
  cmd->add_flag("--overwrite", args->overwrite, "replace an existing database and hloc files");
  cmd->add_option("--hloc-features", args->hloc_features,
                  "also write the features into this hloc-layout HDF5 file (features.h5)");
  cmd->add_option("--hloc-matches", args->hloc_matches,
                  "also write the database's matches into this hloc-layout HDF5 file (matches.h5; its pairs are "
                  "<database>.pairs.txt)");
  cmd->add_option("--reconstruct", args->reconstruct,
                  "then run colmap matches_importer + mapper, writing sparse models into this directory");
  args->reconstruction.Add(cmd);
  cmd->callback([args] {
    // Refuse before any work: a finished database or hloc file is not replaced by accident.
    for (const std::string& out : {args->database, args->hloc_features, args->hloc_matches}) {
      std::error_code ec;
      Check(out.empty() || args->overwrite || !fs::exists(out, ec),
            out + ": exists already (pass --overwrite to replace it)");
    }
    // The mapping comes after the whole export: what would stop it fails now.
    if (!args->reconstruct.empty()) {
      colmap::CheckMapperOutputDirectory(args->reconstruct);
      colmap::FindColmap();
    }
    const colmap::ReconstructionOptions reconstruction = args->reconstruction.ToOptions();
    ColmapExportOptions options;
    options.extraction = args->flags.ToOptions();
    options.extraction.quantize = false;
    args->database_flags.Apply(&options);
    options.matching.neighbour_search = args->flags.MatchingSearch();
    args->reconstruction.ApplyMatching(&options);
    options.hloc_features = args->hloc_features;
    options.hloc_matches = args->hloc_matches;
    ProgressBar extract_bar("extract"), match_bar("match  ");
    options.extract_progress = extract_bar.callback();
    options.match_progress = [&](size_t d, size_t t) { extract_bar.Finish(); match_bar.Update(d, t); };
    ColmapExportResult r = ExportToColmap(args->database, args->images, options);
    match_bar.Finish();
    std::cout << std::fixed << std::setprecision(3) << "ratio test ";
    if (options.matching.ratio > 0) std::cout << options.matching.ratio << "\n";
    else std::cout << "off\n";
    std::cout << std::setprecision(1);  // seconds
    std::cout << "database " << args->database << ": " << r.images.size() << " images, " << r.keypoints
              << " keypoints, " << r.pairs_written << "/" << r.pairs_tried << " pairs with >= " << options.min_matches
              << " matches, " << r.matches << " matches (extraction " << r.extract_seconds << " s, matching "
              << r.match_seconds << " s)\n"
              << "pairs list " << r.pairs_path << std::endl;
    if (args->reconstruct.empty()) return;
    colmap::LargestModel largest =
        colmap::ReconstructFromDatabase(args->database, r.pairs_path, args->images, args->reconstruct,
                                        reconstruction);
    std::cout << colmap::DescribeReconstruction(largest, r.images.size()) << std::endl;
  });
}

}  // namespace geodesc::cli
