#include "commands.h"
#include "eval_commands.h"

namespace geodesc::cli {

void TagModel(const ModelFile& model, nlohmann::json* j) {
  (*j)["model"] = model.id;
  (*j)["model_name"] = model.name();
}

void RegisterEval(CLI::App& app) {
  CLI::App* eval = app.add_subcommand("eval", "Benchmarks (paper §4, §5); each writes --json and plots");
  eval->require_subcommand(1);
  RegisterEvalHomography(eval);
  RegisterEvalHPatches(eval);
  RegisterEvalHPatchesMake(eval);
  RegisterEvalSfm(eval);
  RegisterEvalRatio(eval);
  RegisterEvalCompactness(eval);
  RegisterEvalPatches(eval);
  RegisterEvalReport(eval);
  RegisterEvalTrainingData(eval);
  RegisterEvalRetrieval(eval);
  RegisterEvalConsistency(eval);
}

}  // namespace geodesc::cli
