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

// A model file in the repository, listed at the top of the report so that the
// short ids in the tables can be told apart.
struct ReportedModel {
  std::string file, id, name;  // file name, model id, card name
  int steps = 0;
  bool is_default = false;
};

// Reads every *.json in `results_dir`; `runs` are training run folders
// (config.json + log.csv, see training/trainer.h) whose validation metrics
// make the ablation table (paper Table 2), compared at every validation step
// that all of them reached.
// `study_dir`, where given, adds the training study's table (study_report.h);
// `reconstruction_dir` the reconstruction study's (reconstruction_report.h).
ResultsReport BuildResultsReport(const std::string& results_dir, const std::vector<std::string>& runs = {},
                                 const std::vector<ReportedModel>& models = {}, const std::string& study_dir = "",
                                 const std::string& reconstruction_dir = "");

}  // namespace geodesc
