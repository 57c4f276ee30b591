#include "pipeline/shard.h"

#include <gtest/gtest.h>

#include <set>

#include "support/error_of.h"

namespace geodesc {
namespace {

TEST(Shard, ParsesKOverN) {
  Shard s = ParseShard("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  EXPECT_EQ(s.ToString(), "2/5");
  EXPECT_TRUE(ParseShard("0/1").whole());
}

TEST(Shard, RefusesMalformedShardsInOneLine) {
  for (const char* bad : {"", "3", "5/5", "-1/4", "1/0", "a/b", "1/4x", "1//4"}) {
    std::string e = testing::ErrorOf([&] { ParseShard(bad); });
    EXPECT_NE(e.find("want K/N with 0 <= K < N"), std::string::npos) << bad;
    EXPECT_EQ(e.find('\n'), std::string::npos) << bad;
  }
}

TEST(Shard, SharesPartitionTheItems) {
  for (size_t n : {0, 1, 7, 100}) {
    std::multiset<size_t> seen;
    for (int k = 0; k < 3; ++k)
      for (size_t i : ShardIndices(n, {k, 3})) {
        EXPECT_EQ(static_cast<int>(i % 3), k);
        seen.insert(i);
      }
    ASSERT_EQ(seen.size(), n);
    for (size_t i = 0; i < n; ++i) EXPECT_EQ(seen.count(i), 1u);
  }
  EXPECT_EQ(ShardIndices(5, {}).size(), 5u);
}

}  // namespace
}  // namespace geodesc
