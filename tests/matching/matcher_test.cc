#include "matching/matcher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <tuple>

#include "matching/block_product.h"
#include "support/cpu_skip.h"
#include "support/random_descriptors.h"
#include "util/error.h"

namespace geodesc {
namespace {

using testing::RandomUnitRows;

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
  cv::Mat a = RandomUnitRows(300, 16, 1), b = RandomUnitRows(250, 16, 2);
  // Make some true matches: b's first 100 rows are noisy copies of a's rows 50..149.
  cv::Mat noise = RandomUnitRows(100, 16, 3) * 0.1;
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
  cv::Mat a = RandomUnitRows(5, 8, 4), none(0, 8, CV_32F);
  EXPECT_TRUE(MatchDescriptors(a, none, MatchOptions{}).empty());
  EXPECT_TRUE(MatchDescriptors(none, a, MatchOptions{}).empty());
  // One candidate: no second neighbour, the ratio test cannot reject.
  EXPECT_EQ(MatchDescriptors(a, a.row(2).clone(), MatchOptions{}).size(), 1u);
}

TEST(Matcher, NeighbourTableBothDirections) {
  cv::Mat a = RandomUnitRows(40, 8, 5), b = RandomUnitRows(30, 8, 6);
  NeighbourTable t = TwoNearestNeighbours(a, b, 16);
  for (int j = 0; j < b.rows; ++j) {
    int best = -1; double bd = 1e9;
    for (int i = 0; i < a.rows; ++i) if (cv::norm(a.row(i), b.row(j)) < bd) { bd = cv::norm(a.row(i), b.row(j)); best = i; }
    EXPECT_EQ(t.b_nn1[j], best);
    EXPECT_NEAR(std::sqrt(t.b_d1[j]), bd, 1e-4);
    EXPECT_LE(t.b_d1[j], t.b_d2[j]);
  }
}

// Both neighbours of every row and column against brute force, for sizes that
// leave partial blocks, partial 16-lane vectors and row counts that are not a
// multiple of 4 (the vectorised scan's tails); the scalar scan as well.
TEST(Matcher, TwoNeighboursWithRaggedSizes) {
  for (bool simd : {true, false})
  for (auto [na, nb, block] : {std::tuple{37, 29, 16}, std::tuple{5, 70, 32}, std::tuple{130, 3, 1024}}) {
    SCOPED_TRACE(simd ? "simd" : "scalar");
    cv::Mat a = RandomUnitRows(na, 24, 7 + na), b = RandomUnitRows(nb, 24, 8 + nb);
    NeighbourTable t = TwoNearestNeighbours(a, b, block, simd);
    auto check = [](const cv::Mat& q, const cv::Mat& r, const std::vector<int32_t>& n1, const std::vector<int32_t>& n2,
                    const std::vector<float>& d1, const std::vector<float>& d2) {
      for (int i = 0; i < q.rows; ++i) {
        std::vector<std::pair<double, int>> d;
        for (int j = 0; j < r.rows; ++j) d.push_back({cv::norm(q.row(i), r.row(j)), j});
        std::sort(d.begin(), d.end());
        ASSERT_EQ(n1[i], d[0].second) << i;
        EXPECT_NEAR(std::sqrt(d1[i]), d[0].first, 1e-4);
        if (r.rows > 1) {
          EXPECT_EQ(n2[i], d[1].second) << i;
          EXPECT_NEAR(std::sqrt(d2[i]), d[1].first, 1e-4);
        } else {
          EXPECT_EQ(n2[i], -1);
        }
      }
    };
    check(a, b, t.a_nn1, t.a_nn2, t.a_d1, t.a_d2);
    check(b, a, t.b_nn1, t.b_nn2, t.b_d1, t.b_d2);
  }
}

void ExpectSameTable(const NeighbourTable& x, const NeighbourTable& y) {
  EXPECT_EQ(x.a_nn1, y.a_nn1); EXPECT_EQ(x.a_nn2, y.a_nn2); EXPECT_EQ(x.a_d1, y.a_d1); EXPECT_EQ(x.a_d2, y.a_d2);
  EXPECT_EQ(x.b_nn1, y.b_nn1); EXPECT_EQ(x.b_nn2, y.b_nn2); EXPECT_EQ(x.b_d1, y.b_d1); EXPECT_EQ(x.b_d2, y.b_d2);
}

// The AVX-512 scan and the portable one give the same table bit for bit
// (2 a.b is exact, so the fused and the separate multiply-add round alike).
TEST(Matcher, SimdScanEqualsScalarScan) {
  GEODESC_SKIP_WITHOUT_AVX512();
  cv::Mat a = RandomUnitRows(300, 128, 21), b = RandomUnitRows(257, 128, 22);
  ExpectSameTable(TwoNearestNeighbours(a, b, 64, true), TwoNearestNeighbours(a, b, 64, false));
}

// Without AVX-512 (or with it hidden) asking for the fast path runs the scalar one.
TEST(Matcher, CpuFallbackScanRunsWithoutAvx512) {
  if (HasAvx512Kernels(HostCpu())) GTEST_SKIP() << "AVX-512F present: the fallback is tested with GEODESC_CPU_DISABLE";
  cv::Mat a = RandomUnitRows(70, 32, 23), b = RandomUnitRows(90, 32, 24);
  ExpectSameTable(TwoNearestNeighbours(a, b, 32, true), TwoNearestNeighbours(a, b, 32, false));
}

// Every block-product variant the CPU can run gives a * b^T (to float
// rounding: the kernels sum in different orders), into a strided output.
TEST(BlockProduct, SimdVariantsEqualTheNaiveProduct) {
  const int ni = 37, nj = 53, dim = 128, ld = 64;
  cv::Mat a = RandomUnitRows(ni, dim, 31), b = RandomUnitRows(nj, dim, 32);
  const CpuFeatures& cpu = HostCpu();
  std::vector<std::pair<const char*, BlockProductFn>> variants = {{"sse", BlockProductSse}};
  if (cpu.avx2 && cpu.fma) variants.push_back({"avx2", BlockProductAvx2});
  if (cpu.avx512f && cpu.avx512bw && cpu.avx512dq && cpu.avx512vl && cpu.fma)
    variants.push_back({"avx512", BlockProductAvx512});
  std::printf("block-product variants run here: %zu; chosen: ", variants.size());
  const char* chosen = nullptr;
  BlockProductFor(cpu, &chosen);
  std::printf("%s\n", chosen);
  EXPECT_STREQ(chosen, variants.back().first);
  for (const auto& [name, f] : variants) {
    std::vector<float> s(static_cast<size_t>(ni) * ld, -7.0f);
    f(a.ptr<float>(), b.ptr<float>(), ni, nj, dim, s.data(), ld);
    for (int i = 0; i < ni; ++i) {
      for (int j = 0; j < nj; ++j) EXPECT_NEAR(s[i * ld + j], a.row(i).dot(b.row(j)), 1e-5) << name << " " << i << "," << j;
      for (int j = nj; j < ld; ++j) ASSERT_EQ(s[i * ld + j], -7.0f) << name << ": wrote past the block";
    }
  }
}

TEST(Matcher, ProductChecksumIsTheFirstEntryOfEachBlock) {
  cv::Mat a = RandomUnitRows(40, 8, 9), b = RandomUnitRows(20, 8, 10);
  double want = 0;
  for (int i = 0; i < 40; i += 16)
    for (int j = 0; j < 20; j += 16) want += a.row(i).dot(b.row(j));
  EXPECT_NEAR(BlockedProductChecksum(a, b, 16), want, 1e-4);
}

// One NaN row is at distance NaN from everything, which compares false, so it
// would become every row's nearest neighbour: refused instead, as is infinity.
TEST(Matcher, RefusesNonFiniteDescriptors) {
  const cv::Mat clean = RandomUnitRows(50, 16, 11);
  MatchOptions o;
  ASSERT_GT(MatchDescriptors(clean, clean, o).size(), 40u);
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    cv::Mat a = clean.clone();
    a.at<float>(7, 0) = bad;
    try {
      MatchDescriptors(a, clean, o);
      FAIL() << "no error for " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("first descriptor set: descriptor 7 holds a non-finite value"),
                std::string::npos) << e.what();
    }
    EXPECT_THROW(MatchDescriptors(clean, a, o), Error);
  }
}

// 0 is the library's "off"; negative, 1 or more and NaN are refused.
TEST(Matcher, RatioIsZeroOrInsideTheUnitInterval) {
  const cv::Mat a = RandomUnitRows(20, 16, 12);
  for (float ok : {0.0f, 0.5f, 0.99f}) {
    MatchOptions o;
    o.ratio = ok;
    EXPECT_NO_THROW(MatchDescriptors(a, a, o)) << ok;
  }
  for (float bad : {-1.0f, -0.5f, 1.0f, 1.5f, std::numeric_limits<float>::quiet_NaN()}) {
    MatchOptions o;
    o.ratio = bad;
    EXPECT_THROW(MatchDescriptors(a, a, o), Error) << bad;
  }
}

}  // namespace
}  // namespace geodesc
