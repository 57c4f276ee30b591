#include "training/optimizer.h"

#include "util/error.h"

namespace geodesc {

OptimizerKind ParseOptimizerKind(const std::string& name) {
  if (name == "adam") return OptimizerKind::kAdam;
  if (name == "adamw") return OptimizerKind::kAdamW;
  throw Error("config: optimizer must be adam or adamw, not '" + name + "'");
}

const char* OptimizerKindName(OptimizerKind kind) { return kind == OptimizerKind::kAdam ? "adam" : "adamw"; }

std::unique_ptr<torch::optim::Optimizer> MakeOptimizer(OptimizerKind kind, std::vector<torch::Tensor> parameters,
                                                       double lr, double weight_decay) {
  if (kind == OptimizerKind::kAdamW)
    return std::make_unique<torch::optim::AdamW>(std::move(parameters),
                                                 torch::optim::AdamWOptions(lr).weight_decay(weight_decay));
  return std::make_unique<torch::optim::Adam>(std::move(parameters),
                                              torch::optim::AdamOptions(lr).weight_decay(weight_decay));
}

void SetLearningRate(torch::optim::Optimizer& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
}

}  // namespace geodesc
