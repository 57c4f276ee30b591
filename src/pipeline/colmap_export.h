// Features and matches of an image folder into a COLMAP 3.8 database, matched
// outside COLMAP (its matcher cannot compare GeoDesc descriptors, reference
// §4), ready for `colmap matches_importer --match_type pairs` and `colmap
// mapper`. The database is written in one transaction to a temporary file
// and renamed into place: a failed export leaves nothing behind. The same
// features and matches can also go to hloc's features.h5 and matches.h5.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "describe/feature_extractor.h"
#include "matching/pair_gate.h"
#include "matching/matcher.h"
#include "util/progress.h"

namespace geodesc {

// The extraction of the paths that feed a reconstruction (reconstruct, eval
// sfm, colmap-export): SIFT's frames, not extraction's own default. Chosen by
// camera accuracy against ground truth: with ours-affnet frames the mapper made
// wrong models on two sparse subsets (docs/results/reconstruction-accuracy/CONCLUSION.md).
inline ExtractionOptions ReconstructionExtractionOptions() {
  ExtractionOptions o;
  o.frames.method = FrameMethod::kSift;
  return o;
}

struct ColmapExportOptions {
  ExtractionOptions extraction = ReconstructionExtractionOptions();
  MatchOptions matching;          // ratio <= 0: no ratio test
  // Each pair's putative matches through the pair gate, then (guided) guided
  // matching in its F's band (matching/pair_gate.h); the guided ratio and
  // mutual check are set from `matching` by ExportToColmap.
  PairVerificationOptions verification;
  std::string pairs = "exhaustive";  // see SelectImagePairs
  bool single_camera = false;     // one shared camera (same size images)
  int min_matches = 15;           // pairs with fewer are dropped (ETH protocol)
  // Non-empty: also write the features and the database's matches in hloc's
  // layout (features/hloc_feature_file.h, matching/hloc_match_file.h).
  std::string hloc_features, hloc_matches;
  ProgressCallback extract_progress, match_progress;
};

struct ColmapExportResult {
  std::vector<std::string> images;     // file names, in database id order (id = index + 1)
  std::vector<FeatureSet> features;    // per image
  size_t keypoints = 0;
  size_t pairs_tried = 0, pairs_written = 0, matches = 0;
  size_t pairs_gated_out = 0;          // pairs with matches that the pair gate refused
  std::string pairs_path;              // "<database>.pairs.txt": the pairs that have matches
  std::string model_id, model_name;    // the GeoDesc model that described them; empty for SIFT
  double extract_seconds = 0, match_seconds = 0;
};

// Checks every output (CheckColmapDatabaseOutputs, the hloc files) before the
// first image is read.
ColmapExportResult ExportToColmap(const std::string& database_path, const std::string& image_dir,
                                  const ColmapExportOptions& options);

// Throws Error naming the user's path unless a database of `images` (names)
// and its pairs list can be written at `database_path`: the directory exists
// and is writable, neither path is a directory, no name has whitespace (which
// COLMAP's pair list cannot hold), no other process holds the database's lock.
// For callers to run before the long part.
void CheckColmapDatabaseOutputs(const std::string& database_path, const std::vector<std::string>& images);

// The matches of images i < j (indices into the database's image list).
struct IndexedPairMatches {
  int i = 0, j = 0;
  std::vector<Match> matches;
};

// Writes `images` (names, database ids 1..n in this order) with their
// features, one at a time from `features_of(i)`, and the matches, into a new
// database that replaces `database_path` only when complete; then writes the
// pairs list "<database>.pairs.txt" for matches_importer and returns its path.
// Checks its outputs first (CheckColmapDatabaseOutputs); a failure leaves
// neither file behind, and its message names the user's paths.
std::string WriteColmapDatabase(const std::string& database_path, const std::vector<std::string>& images,
                                const std::function<FeatureSet(size_t)>& features_of,
                                const std::vector<IndexedPairMatches>& matched, bool single_camera);

// uint8 rows for the database: GeoDesc quantised as in describe/quantize.h;
// SIFT and RootSIFT in COLMAP's own scale (unit vector x 512, saturated).
std::vector<uint8_t> DatabaseDescriptors(const FeatureSet& features);

}  // namespace geodesc
