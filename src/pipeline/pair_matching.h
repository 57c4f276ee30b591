// Matching a list of image pairs from a directory of .gdf feature files into
// one .gdmatches file (matching/match_file.h), optionally only one shard's
// share of the pairs: `geodesc match-pairs`, run by Slurm array tasks or Dask
// workers, each writing its own file, merged by colmap_merge.h. The matches
// are the ones colmap-export finds for the same features, pairs and matching
// options (guided matching included).
#pragma once

#include <string>
#include <vector>

#include "matching/pair_gate.h"
#include "matching/matcher.h"
#include "pipeline/shard.h"
#include "util/progress.h"

namespace geodesc {

struct PairMatchingOptions {
  std::string features_dir;          // <image name>.gdf per image
  std::string pairs = "exhaustive";  // a SelectImagePairs scheme or a pairs file
  MatchOptions matching;             // ratio <= 0: no ratio test
  // The pair gate and guided matching, as colmap-export's (the guided ratio
  // and mutual check are `matching`'s).
  PairVerificationOptions verification;
  int min_matches = 15;              // pairs with fewer are not written (as colmap-export)
  Shard shard;
  size_t cached_images = 64;         // feature sets kept in memory at once
  ProgressCallback progress;
  void Check() const;
};

struct PairMatchingResult {
  size_t images = 0;
  size_t pairs_assigned = 0, pairs_written = 0, matches = 0;
  double seconds = 0;
};

// Writes the shard's matches to `out_path` atomically.
PairMatchingResult MatchPairsToFile(const PairMatchingOptions& options, const std::string& out_path);

}  // namespace geodesc
