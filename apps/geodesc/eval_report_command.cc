#include <algorithm>
#include <filesystem>
#include <iostream>

#include "eval_commands.h"
#include "evaluation/markdown_table.h"
#include "evaluation/results_report.h"
#include "network/model_file.h"
#include "training/train_config.h"
#include "util/atomic_file.h"

namespace geodesc::cli {

void RegisterEvalReport(CLI::App* eval) {
  struct Args {
    std::string results = std::string(GEODESC_SOURCE_DIR) + "/docs/results";
    std::string out;
    std::vector<std::string> runs;
    std::string study, reconstruction;
    std::vector<std::string> append;
    std::string models = std::filesystem::path(DefaultModelPath()).parent_path().string();
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = eval->add_subcommand("report", "Collect the benchmarks' JSON files into docs/RESULTS.md");
  cmd->add_option("--results", args->results, "folder of benchmark JSON files (and PNG plots)")->capture_default_str();
  // No default: docs/RESULTS.md is the whole report, and a run given only some sections
  // (say --study) would replace it with a partial one. scripts/results_report.sh passes every
  // section and --out docs/RESULTS.md.
  cmd->add_option("--out", args->out,
                  "Markdown file to write (docs/RESULTS.md is made whole by scripts/results_report.sh)")
      ->required();
  cmd->add_option("--runs", args->runs, "training run folders for the ablation table (config.json + log.csv)");
  cmd->add_option("--study", args->study, "training study folder (scripts/study.sh: docs/results/study)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--reconstruction", args->reconstruction,
                  "reconstruction study folder (scripts/reconstruction_study.sh: docs/results/reconstruction)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--append", args->append,
                  "generated Markdown documents to add at the end as sections (e.g. docs/BEYOND_THE_PAPER.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--models", args->models, "folder of .gdm model files to list (the default model's folder)")
      ->capture_default_str();
  cmd->callback([args] {
    namespace fs = std::filesystem;
    std::vector<ReportedModel> models;
    std::error_code ec;
    if (fs::is_directory(args->models, ec)) {
      for (const auto& e : fs::directory_iterator(args->models)) {
        if (e.path().extension() != ".gdm") continue;
        const ModelFile m = ReadModelFile(e.path().string());
        models.push_back({e.path().filename().string(), m.id, m.name(), m.steps(),
                          fs::equivalent(e.path(), DefaultModelPath(), ec)});
      }
      std::sort(models.begin(), models.end(), [](const ReportedModel& a, const ReportedModel& b) {
        return a.is_default != b.is_default ? a.is_default : a.file < b.file;
      });
    }
    ResultsReportOptions options;
    options.results_dir = args->results;
    options.runs = args->runs;
    options.models = std::move(models);
    options.study_dir = args->study;
    options.study_config_defaults = TrainConfig().ToJson();
    options.reconstruction_dir = args->reconstruction;
    ResultsReport report = BuildResultsReport(options);
    for (const std::string& f : args->append) report.markdown += "\n" + markdown::DemoteHeadings(ReadFileText(f));
    WriteFileAtomic(args->out, report.markdown);
    std::cout << args->out << ": " << report.used.size() << " result files\n";
    for (const std::string& s : report.skipped) std::cerr << "skipped " << s << "\n";
  });
}

}  // namespace geodesc::cli
