// The controlled training study's table (issue 22; scripts/study.sh): one row
// per run record in a study folder, with the configuration keys it changes
// against the `reference` row, its data, and the proxies it was scored on
// (HPatches-format mAP, Oxford matching score / recall, graf 1-3 correct,
// held-out match-set top-1). Part of `geodesc eval report --study`.
#pragma once

#include <string>
#include <vector>

namespace geodesc {

struct StudyRow {
  std::string name;
  std::string changes;   // "optimizer: adamw; jitter_shift: 2", or "" for the reference
  std::string data;      // "29 scenes" / "10 scenes" / "29 scenes, scenes-k12"
  int steps = 0;
  // NaN where the row has not been scored on that benchmark yet.
  double verification, matching, retrieval, matching_score, recall, graf_correct, top1;
};

// Reads `study_dir`/<row>/{config.json, data.txt, patches.json, hpatches.json,
// homography.json, graf1-3.json}; the row named "reference" comes first and
// is what the changes are measured against. Throws Error on a folder without
// a reference row or on unreadable JSON.
std::vector<StudyRow> ReadStudy(const std::string& study_dir);

// The study as a Markdown section; `study_dir`/CONCLUSION.md, where it
// exists, follows the table.
std::string StudyReport(const std::string& study_dir);

}  // namespace geodesc
