// Flags of the commands that run COLMAP's verification and mapper on our
// matches (colmap-export --reconstruct, colmap-merge --reconstruct, eval sfm).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "colmap/reconstruct.h"
#include "extraction_flags.h"
#include "pipeline/colmap_export.h"

namespace geodesc::cli {

// How the pairs are chosen and matched into the database (colmap-export, reconstruct).
struct DatabaseFlags {
  std::string pairs = "exhaustive";
  RatioFlags ratio;  // no flag: the descriptor's own
  bool single_camera = false;
  int min_matches = 15;

  void Add(CLI::App* cmd);
  // Onto `options` (its extraction already set): pairs, ratio, single camera, minimum matches.
  // `default_ratio`: whether no --ratio means the descriptor's own (else: leave options' ratio).
  void Apply(ColmapExportOptions* options, bool default_ratio = true) const;
};

// The pair gate and guided matching (matching/pair_gate.h) of every command
// that matches pairs: colmap-export, reconstruct, eval sfm, match-pairs. The
// defaults shown by --help are the values the fields hold when Add is called.
struct PairVerificationFlags {
  bool gate = PairGateOptions{}.enabled;
  double gate_min_inlier_ratio = PairGateOptions{}.min_inlier_ratio;
  int gate_min_inliers = PairGateOptions{}.min_inliers;
  std::string gate_estimator = "magsac";  // magsac | usac | ransac
  bool guided = false;
  double band_px = GuidedMatchOptions{}.max_epipolar_error_px;  // the guided epipolar band

  // --pair-gate / --no-pair-gate, --pair-gate-min-inlier-ratio, --pair-gate-estimator,
  // --guided / --no-guided, --guided-band
  void Add(CLI::App* cmd);
  // The options (the guided ratio and mutual check are the unconstrained matching's, set later).
  PairVerificationOptions ToOptions() const;
};

struct ReconstructionFlags {
  std::vector<std::string> verification, mapper;  // "Section.name=value"
  bool refine = false;
  PairVerificationFlags pair_verification;

  // with_matching: also the guided-matching flags (commands that match).
  void Add(CLI::App* cmd, bool with_matching = true);
  // `defaults` (a command's own COLMAP options) with these flags: a given
  // option replaces a default of its name (colmap::MergedColmapOptions); throws
  // Error on a malformed option.
  colmap::ReconstructionOptions ToOptions(const colmap::ReconstructionOptions& defaults = {}) const;
  void ApplyMatching(ColmapExportOptions* options) const;  // the pair gate and --guided
};

}  // namespace geodesc::cli
