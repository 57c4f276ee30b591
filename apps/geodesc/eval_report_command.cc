#include <iostream>

#include "eval_commands.h"
#include "evaluation/results_report.h"
#include "util/atomic_file.h"

namespace geodesc::cli {

void RegisterEvalReport(CLI::App* eval) {
  struct Args {
    std::string results = std::string(GEODESC_SOURCE_DIR) + "/docs/results";
    std::string out = std::string(GEODESC_SOURCE_DIR) + "/docs/RESULTS.md";
    std::vector<std::string> runs;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = eval->add_subcommand("report", "Collect the benchmarks' JSON files into docs/RESULTS.md");
  cmd->add_option("--results", args->results, "folder of benchmark JSON files (and PNG plots)")->capture_default_str();
  cmd->add_option("--out", args->out, "Markdown file to write")->capture_default_str();
  cmd->add_option("--runs", args->runs, "training run folders for the ablation table (config.json + log.csv)");
  cmd->callback([args] {
    ResultsReport report = BuildResultsReport(args->results, args->runs);
    WriteFileAtomic(args->out, report.markdown);
    std::cout << args->out << ": " << report.used.size() << " result files\n";
    for (const std::string& s : report.skipped) std::cerr << "skipped " << s << "\n";
  });
}

}  // namespace geodesc::cli
