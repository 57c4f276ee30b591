// The benchmarks under `geodesc eval`, one file each (eval_<name>_command.cc).
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "network/model_file.h"

namespace geodesc::cli {

// Writes the model's id and configuration name into a benchmark's JSON
// ("model", "model_name"): eval report labels and groups rows by them.
void TagModel(const ModelFile& model, nlohmann::json* j);

void RegisterEvalHomography(CLI::App* eval);
void RegisterEvalHPatches(CLI::App* eval);
void RegisterEvalHPatchesMake(CLI::App* eval);
void RegisterEvalSfm(CLI::App* eval);
void RegisterEvalRatio(CLI::App* eval);
void RegisterEvalCompactness(CLI::App* eval);
void RegisterEvalPatches(CLI::App* eval);
void RegisterEvalReport(CLI::App* eval);
void RegisterEvalTrainingData(CLI::App* eval);
void RegisterEvalRetrieval(CLI::App* eval);
void RegisterEvalConsistency(CLI::App* eval);

}  // namespace geodesc::cli
