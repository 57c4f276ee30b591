// Flags of the commands that run COLMAP's verification and mapper on our
// matches (colmap-export --reconstruct, colmap-merge --reconstruct, eval sfm).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "colmap/reconstruct.h"
#include "pipeline/colmap_export.h"

namespace geodesc::cli {

// How the pairs are chosen and matched into the database (colmap-export, reconstruct).
struct DatabaseFlags {
  std::string pairs = "exhaustive";
  float ratio = -1;  // <= 0: the descriptor's own
  bool no_ratio = false, single_camera = false;
  int min_matches = 15;

  void Add(CLI::App* cmd);
  // Onto `options` (its extraction already set): pairs, ratio, single camera, minimum matches.
  // `default_ratio`: whether no --ratio means the descriptor's own (else: leave options' ratio).
  void Apply(ColmapExportOptions* options, bool default_ratio = true) const;
};

struct ReconstructionFlags {
  std::vector<std::string> verification, mapper;  // "Section.name=value"
  bool refine = false;
  bool guided = false;        // guided matching after each pair's fundamental matrix
  double guided_band_px = 4;  // its epipolar band
  double guided_min_inlier_ratio = GuidedMatchOptions{}.min_inlier_ratio;  // pairs it guides
  std::string guided_estimator = "ransac";  // its fundamental matrix: ransac | usac

  // with_matching: also --guided, --guided-band, --guided-min-inlier-ratio, --guided-estimator
  // (commands that match).
  void Add(CLI::App* cmd, bool with_matching = true);
  colmap::ReconstructionOptions ToOptions() const;  // throws Error on a malformed option
  void ApplyMatching(ColmapExportOptions* options) const;  // --guided
};

}  // namespace geodesc::cli
