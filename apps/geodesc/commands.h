// Each subcommand registers itself on the CLI11 app; its callback maps flags
// onto the library's options structs and calls the library, nothing more.
#pragma once

#include <CLI/CLI.hpp>

namespace geodesc::cli {

void RegisterExtract(CLI::App& app);
void RegisterMatch(CLI::App& app);
void RegisterColmapExport(CLI::App& app);
void RegisterReconstruct(CLI::App& app);
void RegisterMatchPairs(CLI::App& app);
void RegisterColmapMerge(CLI::App& app);
void RegisterPairs(CLI::App& app);
void RegisterTrainCodebook(CLI::App& app);
void RegisterInfo(CLI::App& app);
void RegisterBench(CLI::App& app);
void RegisterTrain(CLI::App& app);
void RegisterTrainPca(CLI::App& app);
void RegisterTrainFrames(CLI::App& app);
void RegisterPrepare(CLI::App& app);
void RegisterPrepareWarps(CLI::App& app);
void RegisterEval(CLI::App& app);
void RegisterModelView(CLI::App& app);

}  // namespace geodesc::cli
