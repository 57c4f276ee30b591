// The benchmarks under `geodesc eval`, one file each (eval_<name>_command.cc).
#pragma once

#include <CLI/CLI.hpp>

namespace geodesc::cli {

void RegisterEvalHomography(CLI::App* eval);
void RegisterEvalHPatches(CLI::App* eval);
void RegisterEvalHPatchesMake(CLI::App* eval);

}  // namespace geodesc::cli
