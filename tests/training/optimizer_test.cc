// Adam's weight_decay is L2 (rescaled by Adam), AdamW's is decoupled: one
// step on a weight whose loss gradient is zero tells them apart exactly.
#include "training/optimizer.h"

#include <gtest/gtest.h>

#include "support/error_of.h"

namespace geodesc {
namespace {

double OneStepWithZeroGradient(OptimizerKind kind, double lr, double decay) {
  torch::Tensor w = torch::ones({1}, torch::requires_grad());
  auto optimizer = MakeOptimizer(kind, {w}, lr, decay);
  optimizer->zero_grad();
  (w * 0).sum().backward();
  optimizer->step();
  return w.item<double>();
}

TEST(Optimizer, AdamDecayIsL2AndAdamWDecayIsDecoupled) {
  // AdamW: w -= lr * decay * w; the Adam part sees a zero gradient.
  EXPECT_NEAR(OneStepWithZeroGradient(OptimizerKind::kAdamW, 0.1, 0.1), 1.0 - 0.1 * 0.1, 1e-6);
  // Adam: the decay is the gradient (0.1 w), which Adam's first step turns
  // into a step of lr whatever its size.
  EXPECT_NEAR(OneStepWithZeroGradient(OptimizerKind::kAdam, 0.1, 0.1), 1.0 - 0.1, 1e-6);
  EXPECT_NEAR(OneStepWithZeroGradient(OptimizerKind::kAdam, 0.1, 1e-4), 1.0 - 0.1, 1e-4);
}

TEST(Optimizer, LearningRateIsSetOnEveryGroup) {
  for (OptimizerKind kind : {OptimizerKind::kAdam, OptimizerKind::kAdamW}) {
    torch::Tensor w = torch::ones({2}, torch::requires_grad());
    auto optimizer = MakeOptimizer(kind, {w}, 1e-3, 0);
    SetLearningRate(*optimizer, 0.25);
    for (auto& group : optimizer->param_groups()) EXPECT_DOUBLE_EQ(group.options().get_lr(), 0.25);
  }
}

TEST(Optimizer, NamesRoundTrip) {
  for (OptimizerKind kind : {OptimizerKind::kAdam, OptimizerKind::kAdamW})
    EXPECT_EQ(ParseOptimizerKind(OptimizerKindName(kind)), kind);
  EXPECT_NE(testing::ErrorOf([] { ParseOptimizerKind("sgd"); }).find("adam or adamw"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
