// The losses of the paper's ablation (§3.5, reference §2). Shapes in comments;
// every input is a batch of unit-norm descriptors.
#pragma once

#include <torch/torch.h>

namespace geodesc {

// Structured loss E1 on match sets. f1, f2: [M, N, D] (M match sets of N
// pairs; row i of f1 matches row i of f2). S = f1 f2^T, L = S - alpha diag(S),
// E1 = 1 / (N (N - 1)) sum_ij [max(0, l_ij - l_ii) + max(0, l_ij - l_jj)],
// averaged over the M match sets.
torch::Tensor StructuredLossE1(const torch::Tensor& f1, const torch::Tensor& f2, double alpha);

// Geometric loss E2 = sum_i max(0, beta_i - s_ii) per match set, averaged over
// match sets; beta = 0.7 if s_patch >= 0.5, 0.5 if >= 0.2, else 0.2.
// f1, f2: [M, N, D]; s_patch: [M, N].
torch::Tensor GeometricLossE2(const torch::Tensor& f1, const torch::Tensor& f2, const torch::Tensor& s_patch);
torch::Tensor AdaptiveMargin(const torch::Tensor& s_patch);  // beta per pair

// HardNet (Mishchuk et al. 2017) with anchor swap: anchors a, positives p: [B, D].
// d(a, p) = sqrt(|a|^2 + |p|^2 - 2 a.p + 1e-6); diagonal and entries below
// 0.008 excluded; hardest negative = min over row i and column i;
// loss = mean(max(0, margin + d_ii - d_hardest)).
torch::Tensor HardNetLoss(const torch::Tensor& a, const torch::Tensor& p, double margin);

}  // namespace geodesc
