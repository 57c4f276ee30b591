// The benchmarks under `geodesc eval`, one file each (eval_<name>_command.cc).
#pragma once

#include <CLI/CLI.hpp>

namespace geodesc::cli {

void RegisterEvalHomography(CLI::App* eval);
void RegisterEvalHPatches(CLI::App* eval);
void RegisterEvalHPatchesMake(CLI::App* eval);
void RegisterEvalSfm(CLI::App* eval);
void RegisterEvalRatio(CLI::App* eval);
void RegisterEvalCompactness(CLI::App* eval);
void RegisterEvalPatches(CLI::App* eval);
void RegisterEvalReport(CLI::App* eval);

}  // namespace geodesc::cli
