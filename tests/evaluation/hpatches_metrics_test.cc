// The HPatches AP / AUC (trapezoidal, as hpatches-benchmark utils/metrics.py) on hand-made rankings.
#include <gtest/gtest.h>

#include "evaluation/metrics.h"

namespace geodesc {
namespace {

TEST(TrapezoidalAveragePrecision, HandComputedRanking) {
  // Ranking P N P N: precision 1, 1, 1/2, 2/3, 1/2 at recall 0, 1/2, 1/2, 1, 1;
  // area = 1/2 * (1 + 1) / 2 + 1/2 * (1/2 + 2/3) / 2 = 0.5 + 0.291667.
  std::vector<float> scores = {0.6f, 0.9f, 0.7f, 0.8f};
  std::vector<int> labels = {0, 1, 1, 0};
  EXPECT_NEAR(TrapezoidalAveragePrecision(scores, labels), 0.5 + 7.0 / 24.0, 1e-12);
  // Two more positives that were never retrieved halve it.
  EXPECT_NEAR(TrapezoidalAveragePrecision(scores, labels, 4), (0.5 + 7.0 / 24.0) / 2, 1e-12);
  EXPECT_NEAR(TrapezoidalAveragePrecisionFromRanks({0, 2}, 2), 0.5 + 7.0 / 24.0, 1e-12);
}

TEST(TrapezoidalAveragePrecision, TiesKeepInputOrderAndMinusInfIsNotRetrieved) {
  // Equal scores: the negative listed first ranks first (numpy's stable mergesort).
  EXPECT_NEAR(TrapezoidalAveragePrecision({0.5f, 0.5f}, {0, 1}), 0.5 * (1e-10 + 0.5), 1e-12);
  EXPECT_NEAR(TrapezoidalAveragePrecision({0.5f, 0.5f}, {1, 0}), 1.0, 1e-12);
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_NEAR(TrapezoidalAveragePrecision({1.0f, -inf}, {1, 1}), 0.5, 1e-12);
  EXPECT_EQ(TrapezoidalAveragePrecision({1.0f}, {0}), 0.0);
}

TEST(RocAuc, PerfectReversedAndHandComputed) {
  EXPECT_NEAR(RocAuc({0.9f, 0.8f, 0.1f}, {1, 1, 0}), 1.0, 1e-12);
  EXPECT_NEAR(RocAuc({0.1f, 0.8f, 0.9f}, {1, 1, 0}), 0.0, 1e-12);
  // Ranking P N P N: the first negative sees tpr 1/2, the second tpr 1.
  EXPECT_NEAR(RocAuc({0.9f, 0.8f, 0.7f, 0.6f}, {1, 0, 1, 0}), 0.75, 1e-12);
}

}  // namespace
}  // namespace geodesc
