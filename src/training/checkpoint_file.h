// The training checkpoints of `train` and `train-frames`: one TorchScript
// archive holding the network's and the optimizer's state and the run's
// scalar fields (step, best validation, ...), written whole or not at all, so
// that a run killed at any moment resumes from the last complete one.
#pragma once

#include <torch/torch.h>

#include <string>
#include <utility>
#include <vector>

namespace geodesc {

using CheckpointFields = std::vector<std::pair<std::string, c10::IValue>>;

// Writes `path` atomically: "model" (net), "optimizer" and each field.
void WriteCheckpointFile(const std::string& path, const torch::nn::Module& net, const torch::optim::Optimizer& optimizer,
                         const CheckpointFields& fields);

}  // namespace geodesc
