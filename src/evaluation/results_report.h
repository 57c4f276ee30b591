// `geodesc eval report`: docs/RESULTS.md from the benchmarks' JSON files, in
// the paper's table layouts, with the published figures beside ours where
// the benchmark is comparable. Each JSON says which benchmark wrote it
// ("benchmark": homography, sfm, ratio, compactness, hpatches, match), so
// file names do not matter; unknown files are listed, not guessed at.
#pragma once

#include <string>
#include <vector>

namespace geodesc {

struct ResultsReport {
  std::string markdown;
  std::vector<std::string> used, skipped;  // JSON files read / not understood
};

// Reads every *.json in `results_dir` (links to files in it are relative
// to `link_base`, the folder RESULTS.md lives in).
ResultsReport BuildResultsReport(const std::string& results_dir, const std::string& link_base);

}  // namespace geodesc
