// The losses of one training batch: the tower on both sides of the pairs, in
// the configured precision, then the configured loss in fp32. Shared by the
// trainer and `geodesc bench train`.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "network/l2net.h"
#include "training/train_config.h"

namespace geodesc {

struct BatchLosses {
  torch::Tensor loss, e1, e2;  // loss = e1 + lambda e2 (e2 = 0 unless the GeoDesc loss uses it)
};

// xa, xb: [B, 1, 32, 32] standardised patches, row i of xa matches row i of xb.
// Geometric batches: B = num_sets x set_size and s_patch holds B geometric
// similarities (E2's adaptive margins); random batches: num_sets = 1.
BatchLosses ComputeBatchLosses(L2Net& net, const TrainConfig& config, const torch::Tensor& xa,
                               const torch::Tensor& xb, const std::vector<float>& s_patch, int64_t num_sets,
                               int64_t set_size);

}  // namespace geodesc
