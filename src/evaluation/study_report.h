// The controlled training study's table (scripts/study.sh): one row
// per run record in a study folder, with the configuration keys it changes
// against the closest row above it, its data, and the proxies it was scored on
// (HPatches-format mAP, Oxford matching score / recall, graf 1-3 correct,
// held-out match-set top-1). Part of `geodesc eval report --study`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace geodesc {

// The word of a rows.txt line that names the row's comparator: against=ROW
// (scripts/study.sh does not pass it to the trainer).
inline const std::string kStudyAgainstPrefix = "against=";

struct StudyRow {
  std::string name;
  std::string baseline;  // the row it is read against ("" for the first row, the reference)
  std::string changes;   // against the baseline: "optimizer: adamw; jitter_shift: 2", or ""
  std::string data;      // "29 scenes" / "10 scenes" / "29 scenes, scenes-k12"
  // Which preparation of the scenes the row trained on: 1, 2, ... in table
  // order of first use (COLMAP's mapper is not deterministic, so every fresh
  // preparation differs); 0 where the row has no scenes.json.
  int preparation = 0;
  int steps = 0;
  // NaN where the row has not been scored on that benchmark yet.
  double verification, matching, retrieval, matching_score, recall, graf_correct, top1;
  // HPatches-format with each patch blurred to the model's training blur (eval hpatches --input-blur).
  double blurred_verification, blurred_matching, blurred_retrieval;
};

// Reads `study_dir`/<row>/{config.json, data.txt, scenes.json, patches.json,
// hpatches.json, hpatches-blurred.json, homography.json, graf1-3.json}. Rows come in the order of
// `study_dir`/rows.txt (the rows file the study ran; rows not in it follow by
// name), with "reference" first. Each later row is read against the
// closest scored row above it: the fewest configuration keys changed (plus
// one where the data differs), among the rows trained on the same
// preparation of the scenes where there is one above; ties go to the higher
// row. A row whose line in rows.txt has the word against=ROW is read
// against that row instead, once ROW has a record. Two rows share a preparation when their scenes.json (each scene's
// registered images, SfM points and patches) agree on every scene both
// have. Throws Error on a folder without a reference row or on unreadable
// JSON. `config_defaults` (the trainer's TrainConfig().ToJson(); evaluation/
// does not link the trainer) gives the value of a key that an older row's
// config.json lacks, so that a key the trainer began to write is no change.
std::vector<StudyRow> ReadStudy(const std::string& study_dir, const nlohmann::json& config_defaults = nullptr);

// The study as a Markdown section; `study_dir`/CONCLUSION.md, where it
// exists, follows the table.
std::string StudyReport(const std::string& study_dir, const nlohmann::json& config_defaults = nullptr);

}  // namespace geodesc
