#include "sfm/kd_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace geodesc {
namespace {

TEST(KdTree3, MatchesBruteForce) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(u(rng), u(rng), 0.1 * u(rng));
  for (int i = 0; i < 50; ++i) pts.push_back(pts[i]);  // duplicates
  const KdTree3 tree(pts);
  std::vector<std::pair<double, int>> got;
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3d query(u(rng), u(rng), u(rng));
    const int k = 1 + q % 20;
    tree.Nearest(query, k, &got);
    std::vector<double> all;
    for (const auto& p : pts) all.push_back((p - query).squaredNorm());
    std::sort(all.begin(), all.end());
    ASSERT_EQ(got.size(), static_cast<size_t>(k));
    for (int i = 0; i < k; ++i) {
      EXPECT_DOUBLE_EQ(got[i].first, all[i]);
      EXPECT_DOUBLE_EQ((pts[got[i].second] - query).squaredNorm(), got[i].first);
    }
  }
}

TEST(KdTree3, SmallAndEmpty) {
  const KdTree3 empty({});
  std::vector<std::pair<double, int>> got;
  empty.Nearest(Eigen::Vector3d::Zero(), 5, &got);
  EXPECT_TRUE(got.empty());
  const KdTree3 two({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)});
  two.Nearest(Eigen::Vector3d(0.9, 0, 0), 5, &got);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].second, 1);
  EXPECT_EQ(got[1].second, 0);
}

}  // namespace
}  // namespace geodesc
