#include "matching/matcher.h"

#include <gtest/gtest.h>

#include <random>

namespace geodesc {
namespace {

cv::Mat RandomUnit(int n, int d, uint64_t seed) {
  cv::Mat m(n, d, CV_32F);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::NORMAL, 0, 1);
  for (int i = 0; i < n; ++i) m.row(i) /= cv::norm(m.row(i));
  return m;
}

// The naive reference: full distance matrix, mutual check, ratio on A's side.
std::vector<Match> Naive(const cv::Mat& a, const cv::Mat& b, const MatchOptions& o) {
  std::vector<Match> out;
  auto dist = [&](int i, int j) { return cv::norm(a.row(i), b.row(j)); };
  for (int i = 0; i < a.rows; ++i) {
    int j1 = -1; double d1 = 1e9, d2 = 1e9;
    for (int j = 0; j < b.rows; ++j) {
      double d = dist(i, j);
      if (d < d1) { d2 = d1; d1 = d; j1 = j; } else if (d < d2) { d2 = d; }
    }
    int back = -1; double db = 1e9;
    for (int k = 0; k < a.rows; ++k) if (dist(k, j1) < db) { db = dist(k, j1); back = k; }
    if (o.mutual && back != i) continue;
    if (o.ratio > 0 && o.ratio < 1 && b.rows > 1 && d1 > o.ratio * d2) continue;
    out.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(j1), static_cast<float>(d1)});
  }
  return out;
}

TEST(Matcher, BlockedEqualsNaive) {
  cv::Mat a = RandomUnit(300, 16, 1), b = RandomUnit(250, 16, 2);
  // Make some true matches: b's first 100 rows are noisy copies of a's rows 50..149.
  cv::Mat noise = RandomUnit(100, 16, 3) * 0.1;
  for (int i = 0; i < 100; ++i) {
    cv::Mat r = a.row(50 + i) + noise.row(i);
    r /= cv::norm(r);
    r.copyTo(b.row(i));
  }
  for (float ratio : {0.0f, 0.8f, 0.95f}) {
    for (bool mutual : {true, false}) {
      MatchOptions o;
      o.ratio = ratio;
      o.mutual = mutual;
      o.block_size = 64;  // several blocks in both directions
      std::vector<Match> got = MatchDescriptors(a, b, o), want = Naive(a, b, o);
      ASSERT_EQ(got.size(), want.size()) << "ratio " << ratio << " mutual " << mutual;
      for (size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got[k].a, want[k].a);
        EXPECT_EQ(got[k].b, want[k].b);
        EXPECT_NEAR(got[k].distance, want[k].distance, 1e-3);
      }
    }
  }
  MatchOptions strict;
  strict.ratio = 0.8f;
  EXPECT_GE(MatchDescriptors(a, b, strict).size(), 90u);  // the planted matches survive
}

TEST(Matcher, EmptyAndSingleInputs) {
  cv::Mat a = RandomUnit(5, 8, 4), none(0, 8, CV_32F);
  EXPECT_TRUE(MatchDescriptors(a, none, MatchOptions{}).empty());
  EXPECT_TRUE(MatchDescriptors(none, a, MatchOptions{}).empty());
  // One candidate: no second neighbour, the ratio test cannot reject.
  EXPECT_EQ(MatchDescriptors(a, a.row(2).clone(), MatchOptions{}).size(), 1u);
}

TEST(Matcher, NeighbourTableBothDirections) {
  cv::Mat a = RandomUnit(40, 8, 5), b = RandomUnit(30, 8, 6);
  NeighbourTable t = TwoNearestNeighbours(a, b, 16);
  for (int j = 0; j < b.rows; ++j) {
    int best = -1; double bd = 1e9;
    for (int i = 0; i < a.rows; ++i) if (cv::norm(a.row(i), b.row(j)) < bd) { bd = cv::norm(a.row(i), b.row(j)); best = i; }
    EXPECT_EQ(t.b_nn1[j], best);
    EXPECT_NEAR(std::sqrt(t.b_d1[j]), bd, 1e-4);
    EXPECT_LE(t.b_d1[j], t.b_d2[j]);
  }
}

}  // namespace
}  // namespace geodesc
