// `geodesc eval report`: docs/RESULTS.md from the benchmarks' JSON files, in
// the paper's table layouts, with the published figures beside ours where
// the benchmark is comparable. Each JSON says which benchmark wrote it
// ("benchmark": homography, sfm, ratio, compactness, hpatches, match), so
// file names do not matter; unknown files are listed, not guessed at.
#pragma once

#include <nlohmann/json.hpp>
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

struct ResultsReportOptions {
  std::string results_dir;  // every *.json here is read
  // Training run folders (config.json + log.csv, see training/trainer.h) whose
  // validation metrics make the ablation table (paper Table 2), compared at
  // every validation step that all of them reached.
  std::vector<std::string> runs;
  std::vector<ReportedModel> models;
  // Where given, the training study's table (study_report.h), read with the
  // trainer's configuration defaults.
  std::string study_dir;
  nlohmann::json study_config_defaults;
  std::string reconstruction_dir;  // where given, the reconstruction study's table (reconstruction_report.h)

  void Check() const;
};

ResultsReport BuildResultsReport(const ResultsReportOptions& options);

}  // namespace geodesc
