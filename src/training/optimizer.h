// The optimiser of a training run (TrainConfig::optimizer). LibTorch's Adam
// adds weight_decay * w to the gradient (L2), which Adam then rescales by
// 1 / sqrt(v); AdamW decouples it (w -= lr * decay * w after the Adam step).
// With BatchNorm after every convolution and an L2 norm at the end, every
// weight of L2-Net is scale-invariant: L2 under Adam shrinks the weights once
// E1 saturates and so inflates the effective step (the training study measured it).
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

namespace geodesc {

enum class OptimizerKind { kAdam, kAdamW };
OptimizerKind ParseOptimizerKind(const std::string& name);  // adam | adamw; throws Error
const char* OptimizerKindName(OptimizerKind kind);

std::unique_ptr<torch::optim::Optimizer> MakeOptimizer(OptimizerKind kind, std::vector<torch::Tensor> parameters,
                                                       double lr, double weight_decay);

// Every parameter group's learning rate (the schedule sets it each step).
void SetLearningRate(torch::optim::Optimizer& optimizer, double lr);

}  // namespace geodesc
