#include "training/losses.h"

#include <gtest/gtest.h>

namespace geodesc {
namespace {

// f1 = I, f2 = [[0.6, 0.8], [1, 0]]: S = [[0.6, 1], [0.8, 0]].
torch::Tensor F1() { return torch::tensor({1.0f, 0.0f, 0.0f, 1.0f}).view({1, 2, 2}); }
torch::Tensor F2() { return torch::tensor({0.6f, 0.8f, 1.0f, 0.0f}).view({1, 2, 2}); }

TEST(Losses, StructuredE1HandComputed) {
  // L = [[0.36, 1], [0.8, 0]]; terms (0,1): 0.64 + 1, (1,0): 0.8 + 0.44; / (2 * 1).
  torch::Tensor f1 = F1().requires_grad_(true);
  torch::Tensor e1 = StructuredLossE1(f1, F2(), 0.4);
  EXPECT_NEAR(e1.item<double>(), 1.44, 1e-6);
  e1.backward();
  // dE/ds00 = -0.6 (l00 = 0.6 s00 enters two active hinges with weight -1/2 each),
  // dE/ds01 = 1, dE/ds10 = (1 + 1) / 2 = 1, dE/ds11 = -1 * 0.6 ... see below.
  // dE/df1[0] = -0.6 f2[0] + 1 f2[1] = (0.64, -0.48).
  torch::Tensor g = f1.grad();
  EXPECT_NEAR(g[0][0][0].item<double>(), 0.64, 1e-6);
  EXPECT_NEAR(g[0][0][1].item<double>(), -0.48, 1e-6);
  // Row 1: dE/ds10 = 1, dE/ds11 = 0.6 * (-1) (l11 in two active hinges) -> 1 * f2[0] - 0.6 f2[1].
  EXPECT_NEAR(g[0][1][0].item<double>(), 0.6 - 0.6, 1e-6);
  EXPECT_NEAR(g[0][1][1].item<double>(), 0.8, 1e-6);
  // Perfectly separated sets give zero loss.
  EXPECT_NEAR(StructuredLossE1(F1(), F1(), 0.4).item<double>(), 0.0, 1e-9);
}

TEST(Losses, StructuredE1AveragesMatchSets) {
  torch::Tensor f1 = torch::cat({F1(), F1()}), f2 = torch::cat({F2(), F1()});
  EXPECT_NEAR(StructuredLossE1(f1, f2, 0.4).item<double>(), 1.44 / 2, 1e-6);
}

TEST(Losses, GeometricE2HandComputed) {
  torch::Tensor margins = AdaptiveMargin(torch::tensor({0.6f, 0.5f, 0.3f, 0.2f, 0.1f}));
  std::vector<float> want = {0.7f, 0.7f, 0.5f, 0.5f, 0.2f};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(margins[i].item<float>(), want[i], 1e-7);
  // s00 = 0.6 with S_patch 0.6 (beta 0.7): 0.1; s11 = 0 with S_patch 0.3 (beta 0.5): 0.5.
  torch::Tensor f1 = F1().requires_grad_(true);
  torch::Tensor e2 = GeometricLossE2(f1, F2(), torch::tensor({0.6f, 0.3f}).view({1, 2}));
  EXPECT_NEAR(e2.item<double>(), 0.6, 1e-6);
  e2.backward();
  EXPECT_NEAR(f1.grad()[0][0][0].item<double>(), -0.6, 1e-6);
  EXPECT_NEAR(f1.grad()[0][0][1].item<double>(), -0.8, 1e-6);
  EXPECT_NEAR(f1.grad()[0][1][0].item<double>(), -1.0, 1e-6);
}

TEST(Losses, HardNetHandComputed) {
  torch::Tensor a = F1().view({2, 2}).requires_grad_(true), p = F2().view({2, 2});
  // d00 = sqrt(0.8 + 1e-6), d01 = 0.001 (< 0.008: excluded), d10 = sqrt(0.4 + 1e-6), d11 = sqrt(2 + 1e-6).
  // Hardest negatives: both d10. Loss = mean(1 + d00 - d10, 1 + d11 - d10).
  double d00 = std::sqrt(0.8 + 1e-6), d10 = std::sqrt(0.4 + 1e-6), d11 = std::sqrt(2 + 1e-6);
  torch::Tensor loss = HardNetLoss(a, p, 1.0);
  EXPECT_NEAR(loss.item<double>(), ((1 + d00 - d10) + (1 + d11 - d10)) / 2, 1e-5);
  EXPECT_NEAR(HardNetLoss(a, p, 0.6).item<double>(), ((0.6 + d00 - d10) + (0.6 + d11 - d10)) / 2, 1e-5);
  loss.backward();
  // d d(a, p) / d a = (a - p) / d; a0 only enters d00 (and d01, excluded).
  EXPECT_NEAR(a.grad()[0][0].item<double>(), 0.5 * (1.0 - 0.6) / d00, 1e-5);
  // a1 enters d11 (+) and d10 (-, twice); x components (a1 - p1).x = -1, (a1 - p0).x = -0.6.
  EXPECT_NEAR(a.grad()[1][0].item<double>(), 0.5 * (-1.0 / d11 + 2 * 0.6 / d10), 1e-5);
}

TEST(Losses, GradientsMatchFiniteDifferences) {
  torch::manual_seed(0);
  auto unit = [](torch::Tensor t) { return t / t.norm(2, -1, true); };
  torch::Tensor f1 = unit(torch::randn({2, 5, 8}, torch::kFloat64)), f2 = unit(torch::randn({2, 5, 8}, torch::kFloat64));
  torch::Tensor sp = torch::rand({2, 5}, torch::kFloat64);
  auto loss = [&](const torch::Tensor& x) {
    return StructuredLossE1(x, f2, 0.4) + 0.2 * GeometricLossE2(x, f2, sp) +
           HardNetLoss(x.view({10, 8}), f2.view({10, 8}), 1.0);
  };
  torch::Tensor x = f1.clone().requires_grad_(true);
  loss(x).backward();
  torch::Tensor g = x.grad();
  const double h = 1e-6;
  for (int k = 0; k < 20; ++k) {
    int64_t i = k % 2, j = k % 5, d = (k * 3) % 8;
    torch::Tensor up = f1.clone(), down = f1.clone();
    up[i][j][d] += h;
    down[i][j][d] -= h;
    double numeric = (loss(up).item<double>() - loss(down).item<double>()) / (2 * h);
    EXPECT_NEAR(g[i][j][d].item<double>(), numeric, 1e-5) << k;
  }
}

}  // namespace
}  // namespace geodesc
