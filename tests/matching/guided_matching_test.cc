#include "matching/guided_matching.h"
#include "matching/pair_gate.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <set>

#include "support/random_descriptors.h"
#include "util/error.h"

namespace geodesc {
namespace {

using testing::RandomUnitRows;

// Two rectified cameras, the second moved along x: x_b = x_a - f B / Z,
// y_b = y_a, so F = [e2]_x with e2 = (1, 0, 0) and every epipolar line is a row.
const cv::Mat kRowF = (cv::Mat_<double>(3, 3) << 0, 0, 0, 0, 0, -1, 0, 1, 0);

// n true correspondences at random depths (descriptors: noisy copies), and in
// image b, for each of them, a look-alike (almost the same descriptor) on
// another row: the unconstrained ratio test cannot tell the two apart.
struct TwoViews {
  Keypoints ka, kb;
  cv::Mat a, b;
  int n = 0;
};

TwoViews MakeTwoViews(int n, double distractor_offset_px, uint64_t seed) {
  TwoViews v;
  v.n = n;
  std::mt19937 rng(static_cast<uint32_t>(seed));
  std::uniform_real_distribution<float> x(50, 950), y(50, 700), depth(2, 20);
  const int dim = 32;
  v.a = RandomUnitRows(n, dim, seed);
  v.b.create(2 * n, dim, CV_32F);
  const cv::Mat noise = RandomUnitRows(2 * n, dim, seed + 1);
  for (int i = 0; i < n; ++i) {
    Keypoint p;
    p.x = x(rng);
    p.y = y(rng);
    v.ka.push_back(p);
    Keypoint q = p;
    q.x = p.x - 800.0f * 0.5f / depth(rng);
    v.kb.push_back(q);
    cv::Mat t = v.a.row(i) + 0.05 * noise.row(i);
    t /= cv::norm(t);
    t.copyTo(v.b.row(i));
  }
  for (int i = 0; i < n; ++i) {
    Keypoint d = v.kb[i];
    d.y += static_cast<float>(distractor_offset_px);
    v.kb.push_back(d);
    cv::Mat t = v.a.row(i) + 0.05 * noise.row(n + i);
    t /= cv::norm(t);
    t.copyTo(v.b.row(n + i));
  }
  return v;
}

size_t CountTrue(const std::vector<Match>& matches) {
  size_t k = 0;
  for (const Match& m : matches) k += m.a == m.b;
  return k;
}

TEST(GuidedMatching, BandKeepsTheTrueMatchAndDropsLookAlikesOffTheLine) {
  const TwoViews v = MakeTwoViews(400, 30, 7);
  MatchOptions plain;
  plain.ratio = 0.8f;
  const std::vector<Match> unconstrained = MatchDescriptors(v.a, v.b, plain);
  GuidedMatchOptions o;
  o.ratio = 0.8f;
  const std::vector<Match> guided = MatchAlongEpipolarLines(v.a, v.b, v.ka, v.kb, kRowF, o);
  // The look-alikes defeat the ratio test without the geometry ...
  EXPECT_LT(CountTrue(unconstrained), 40u);
  // ... and lie 30 px off the line, so the band leaves only the true match.
  EXPECT_EQ(guided.size(), 400u);
  EXPECT_EQ(CountTrue(guided), 400u);
}

TEST(GuidedMatching, BandWidthDecides) {
  // Look-alikes 3 px off the line: inside a 4 px band (ratio test rejects the
  // pair), outside a 2 px band.
  const TwoViews v = MakeTwoViews(200, 3, 11);
  GuidedMatchOptions o;
  o.ratio = 0.8f;
  o.max_epipolar_error_px = 4;
  EXPECT_LT(MatchAlongEpipolarLines(v.a, v.b, v.ka, v.kb, kRowF, o).size(), 20u);
  o.max_epipolar_error_px = 2;
  EXPECT_EQ(CountTrue(MatchAlongEpipolarLines(v.a, v.b, v.ka, v.kb, kRowF, o)), 200u);
}

TEST(PairGate, GuidesInTheBandOfItsOwnFundamentalMatrix) {
  const TwoViews v = MakeTwoViews(300, 25, 3);
  // Putative matches: the true ones of every third point (what a strict ratio test keeps).
  std::vector<Match> putative;
  for (uint32_t i = 0; i < 300; i += 3) putative.push_back({i, i, 0});
  PairVerificationOptions o;
  o.guided = true;
  o.guided_matching.ratio = 0.8f;
  o.gate.verification.threshold_px = 1;
  const std::vector<Match> guided = VerifiedPairMatches(v.a, v.b, v.ka, v.kb, putative, o);
  EXPECT_GE(CountTrue(guided), 290u);
  EXPECT_LE(guided.size() - CountTrue(guided), 3u);
  // Without guiding, a pair that passes keeps its putative matches as they are.
  o.guided = false;
  EXPECT_EQ(VerifiedPairMatches(v.a, v.b, v.ka, v.kb, putative, o).size(), putative.size());
  // Fewer putative matches than the gate's 25 inliers: the pair contributes nothing.
  const std::vector<Match> few(putative.begin(), putative.begin() + 10);
  EXPECT_TRUE(VerifiedPairMatches(v.a, v.b, v.ka, v.kb, few, o).empty());
  // A disabled gate passes every pair as it is (COLMAP's verification alone decides).
  o.gate.enabled = false;
  EXPECT_EQ(VerifiedPairMatches(v.a, v.b, v.ka, v.kb, few, o).size(), few.size());
  o.guided = true;
  EXPECT_THROW(o.Check(), Error);  // guiding needs the gate's F
}

TEST(PairGate, InlierRatioDecides) {
  const TwoViews v = MakeTwoViews(300, 25, 7);
  // 100 true matches among 300 putative ones (every third; the rest pair a
  // point with a random other): F is found, on a third of the matches.
  std::mt19937 rng(11);
  std::uniform_int_distribution<uint32_t> other(0, 299);
  std::vector<Match> putative;
  for (uint32_t i = 0; i < 300; ++i) {
    uint32_t j = i;
    while (i % 3 != 0 && j == i) j = other(rng);
    putative.push_back({i, j, 0});
  }
  PairVerificationOptions o;
  o.guided = true;
  o.guided_matching.ratio = 0.8f;
  o.gate.verification.threshold_px = 1;
  // At COLMAP's quarter it passes: the band recovers the true matches.
  EXPECT_GE(CountTrue(VerifiedPairMatches(v.a, v.b, v.ka, v.kb, putative, o)), 250u);
  // Asking for half: the pair is dropped, not kept unverified.
  o.gate.min_inlier_ratio = 0.5;
  EXPECT_TRUE(VerifiedPairMatches(v.a, v.b, v.ka, v.kb, putative, o).empty());
  o.gate.min_inlier_ratio = 1.5;
  EXPECT_THROW(o.Check(), Error);
}

TEST(PairGate, UnrelatedViewsFailForEveryEstimator) {
  // Two unrelated images: keypoints anywhere, matched at random (a few
  // hundred ratio-test matches of look-alikes). A fundamental matrix always
  // collects some chance inliers within 4 px; the inlier ratio keeps them out.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> x(0, 1600), y(0, 1067);
  Keypoints ka, kb;
  std::vector<Match> putative;
  for (uint32_t i = 0; i < 300; ++i) {
    Keypoint p, q;
    p.x = x(rng), p.y = y(rng), q.x = x(rng), q.y = y(rng);
    ka.push_back(p);
    kb.push_back(q);
    putative.push_back({i, i, 0});
  }
  for (RansacMethod method : {RansacMethod::kMagsac, RansacMethod::kUsacAccurate, RansacMethod::kRansac}) {
    PairGateOptions o;
    o.verification.method = method;
    const PairGateResult r = GatePair(ka, kb, putative, o);
    EXPECT_FALSE(r.passed);
    // Chance alone comes near COLMAP's 15 inliers: the ratio keeps it out.
    std::printf("[ chance   ] estimator %d: %zu of 300 inliers\n", static_cast<int>(method), r.num_inliers);
    o.min_inlier_ratio = 0;
    o.min_inliers = 8;
    EXPECT_EQ(GatePair(ka, kb, putative, o).passed, r.num_inliers >= 8);
  }
}

TEST(GuidedMatching, RejectsBadInput) {
  const TwoViews v = MakeTwoViews(20, 30, 5);
  GuidedMatchOptions o;
  o.max_epipolar_error_px = 0;
  EXPECT_THROW(MatchAlongEpipolarLines(v.a, v.b, v.ka, v.kb, kRowF, o), Error);
  PairGateOptions gate;
  gate.verification.model = GeometryModel::kHomography;
  EXPECT_THROW(gate.Check(), Error);
  o = GuidedMatchOptions{};
  EXPECT_THROW(MatchAlongEpipolarLines(v.a, v.b, v.ka, v.kb, cv::Mat::eye(2, 2, CV_64F), o), Error);
  Keypoints short_kb(v.kb.begin(), v.kb.end() - 1);
  EXPECT_THROW(MatchAlongEpipolarLines(v.a, v.b, v.ka, short_kb, kRowF, o), Error);
  EXPECT_TRUE(MatchAlongEpipolarLines(cv::Mat(0, 32, CV_32F), v.b, {}, v.kb, kRowF, o).empty());
}

}  // namespace
}  // namespace geodesc
