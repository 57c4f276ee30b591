#include "util/statistics.h"

#include <gtest/gtest.h>

namespace geodesc {
namespace {

TEST(Statistics, MedianOfOddAndEvenCountsAndNone) {
  EXPECT_DOUBLE_EQ(Median({5, 1, 3}), 3.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);  // the two middle samples averaged
  EXPECT_DOUBLE_EQ(Median({7}), 7.0);
  EXPECT_DOUBLE_EQ(Median({}), 0.0);
}

TEST(Statistics, MedianLeavesTheCallersSamplesAlone) {
  std::vector<double> v = {9, 2, 5, 1};
  EXPECT_DOUBLE_EQ(Median(v), 3.5);
  EXPECT_EQ(v, (std::vector<double>{9, 2, 5, 1}));
}

TEST(Statistics, Mean) {
  EXPECT_DOUBLE_EQ(Mean({1, 2, 6}), 3.0);
  EXPECT_DOUBLE_EQ(Mean({}), 0.0);
}

}  // namespace
}  // namespace geodesc
