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

// Guided matching after each pair's fundamental matrix (every command that
// matches pairs: colmap-export, reconstruct, eval sfm, match-pairs).
struct GuidedFlags {
  bool enabled = false;
  double band_px = 4;  // its epipolar band
  double min_inlier_ratio = GuidedMatchOptions{}.min_inlier_ratio;  // pairs it guides
  std::string estimator = "ransac";  // its fundamental matrix: ransac | usac

  // --guided / --no-guided, --guided-band, --guided-min-inlier-ratio, --guided-estimator
  void Add(CLI::App* cmd);
  // The options (ratio and mutual check are the unconstrained matching's, set by the caller).
  GuidedMatchOptions ToOptions(int min_matches) const;
};

struct ReconstructionFlags {
  std::vector<std::string> verification, mapper;  // "Section.name=value"
  bool refine = false;
  GuidedFlags guided;

  // with_matching: also the guided-matching flags (commands that match).
  void Add(CLI::App* cmd, bool with_matching = true);
  colmap::ReconstructionOptions ToOptions() const;  // throws Error on a malformed option
  void ApplyMatching(ColmapExportOptions* options) const;  // --guided
};

}  // namespace geodesc::cli
