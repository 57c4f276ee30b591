// The three HPatches tasks on synthetic descriptors: perfect ones score 1,
// random ones the chance level, identical ones the tie rule of the official code.
#include <gtest/gtest.h>

#include <random>

#include "evaluation/hpatches_tasks.h"
#include "support/error_of.h"

namespace geodesc {
namespace {

cv::Mat RandomUnitRows(int n, std::mt19937& rng) {
  std::normal_distribution<float> g;
  cv::Mat m(n, 128, CV_32F);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < 128; ++c) m.at<float>(r, c) = g(rng);
    m.row(r) /= cv::norm(m.row(r));
  }
  return m;
}

// `same`: patch k has one descriptor in all 16 images (a perfect descriptor).
std::vector<HPatchesDescribed> Synthetic(int sequences, int n, bool same, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<HPatchesDescribed> out;
  for (int s = 0; s < sequences; ++s) {
    HPatchesDescribed d;
    d.name = (s % 2 ? "i_seq" : "v_seq") + std::to_string(s);
    cv::Mat base = RandomUnitRows(n, rng);
    for (int t = 0; t < kHPatchesImageCount; ++t) d.descriptors.push_back(same ? base.clone() : RandomUnitRows(n, rng));
    d.ref_patch_std.assign(static_cast<size_t>(n), 20.0f);
    out.push_back(d);
  }
  return out;
}

HPatchesTaskOptions Small() {
  HPatchesTaskOptions o;
  o.verification_pairs = 20000;
  o.retrieval_queries = 200;
  o.retrieval_distractors = 1000;
  o.pool_sizes = {100, 500, 1000};
  return o;
}

TEST(HPatchesTasks, PerfectDescriptorsScoreOneEverywhere) {
  nlohmann::json r = EvaluateHPatches(Synthetic(4, 300, true, 1), Small());
  EXPECT_NEAR(r["mean"]["verification"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(r["mean"]["matching"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(r["mean"]["retrieval"].get<double>(), 1.0, 1e-9);
  for (const char* l : {"e", "h", "t"}) {
    EXPECT_NEAR(r["verification"][l]["inter"]["auc"].get<double>(), 1.0, 1e-9);
    EXPECT_NEAR(r["matching"][l]["view"].get<double>(), 1.0, 1e-9);
    EXPECT_NEAR(r["matching"][l]["illum"].get<double>(), 1.0, 1e-9);
  }
}

TEST(HPatchesTasks, RandomDescriptorsScoreChance) {
  const int n = 200;
  nlohmann::json r = EvaluateHPatches(Synthetic(4, n, false, 2), Small());
  // Imbalanced verification: 0.2 positives per negative, precision ~ 1/6.
  EXPECT_NEAR(r["verification"]["e"]["inter"]["ap"].get<double>(), 0.2 / 1.2, 0.02);
  EXPECT_NEAR(r["verification"]["t"]["intra"]["ap"].get<double>(), 0.2 / 1.2, 0.02);
  EXPECT_NEAR(r["verification"]["h"]["inter"]["auc"].get<double>(), 0.5, 0.02);
  // Matching: the nearest neighbour is right once in n, and the AP (all n
  // patches as positives) lower still.
  double sr = r["matching"]["e"]["view_success_rate"].get<double>();
  EXPECT_GT(sr, 0.0);
  EXPECT_LT(sr, 4.0 / n);
  EXPECT_LT(r["matching"]["mean"].get<double>(), 2.0 / n);
  // Retrieval: 5 positives in a pool of 100 or more.
  EXPECT_LT(r["retrieval"]["e"]["100"].get<double>(), 0.2);
  EXPECT_LT(r["retrieval"]["mean"].get<double>(), 0.1);
  EXPECT_GT(r["retrieval"]["mean"].get<double>(), 0.0);
}

TEST(HPatchesTasks, IdenticalDescriptorsRankNegativesFirst) {
  // Every distance is 0: the official code lists negatives before positives,
  // and its stable sort keeps them ahead. With 10 pairs, 2 positives count in
  // the imbalanced AP at ranks 10 and 11:
  //   ((1e-10 / 10 + 1/11) / 2 + (1/11 + 2/12) / 2) / 2.
  std::vector<HPatchesDescribed> seqs = Synthetic(2, 5, true, 3);
  for (HPatchesDescribed& s : seqs)
    for (cv::Mat& d : s.descriptors) d.setTo(0.1f);
  HPatchesTaskOptions o = Small();
  o.verification_pairs = 10;
  nlohmann::json v = EvaluateVerification(seqs, o);
  const double expected = ((1e-11 + 1.0 / 11) / 2 + (1.0 / 11 + 2.0 / 12) / 2) / 2;
  EXPECT_NEAR(v["e"]["inter"]["ap"].get<double>(), expected, 1e-12);
  EXPECT_NEAR(v["t"]["intra"]["ap"].get<double>(), expected, 1e-12);
  EXPECT_NEAR(v["e"]["intra"]["auc"].get<double>(), 0.0, 1e-12);
  EXPECT_EQ(v["imbalanced_positives"].get<size_t>(), 2u);
}

TEST(HPatchesTasks, RetrievalPoolsPutPositivesFirstAndCutAtTheSize) {
  // Every ref patch has descriptor u, every target u + delta: each distractor
  // (distance 0) ranks ahead of the 5 positives, so a pool of k puts them at
  // ranks k - 5 .. k - 1. Targets equal to u instead tie with the distractors,
  // and the positives, listed first, rank first: AP 1.
  for (bool tie : {false, true}) {
    std::vector<HPatchesDescribed> seqs = Synthetic(2, 50, true, 5);
    for (HPatchesDescribed& s : seqs)
      for (int t = 0; t < kHPatchesImageCount; ++t) s.descriptors[t].setTo(t == 0 || tie ? 0.1f : 0.2f);
    HPatchesTaskOptions o = Small();
    o.retrieval_queries = 20;
    o.retrieval_distractors = 50;
    o.pool_sizes = {10, 15};
    nlohmann::json r = EvaluateRetrieval(seqs, o);
    ASSERT_GE(r["pool_limit_min"].get<size_t>(), 15u);  // both pools are full for every query
    for (size_t k : {10, 15}) {
      double expected = 1.0;
      if (!tie) {
        expected = 0;
        const double ahead = static_cast<double>(k - 5);
        for (int j = 0; j < 5; ++j) expected += 0.5 * (j / (ahead + j) + (j + 1) / (ahead + j + 1)) / 5;
      }
      EXPECT_NEAR(r["e"][std::to_string(k)].get<double>(), expected, 1e-9) << k << " tie " << tie;
      EXPECT_NEAR(r["t"][std::to_string(k)].get<double>(), expected, 1e-9) << k << " tie " << tie;
    }
  }
}

TEST(HPatchesTasks, SplitsAndErrors) {
  std::vector<std::string> have = {"i_leuven", "v_bark", "v_graffiti"};
  EXPECT_EQ(HPatchesSplit("illum", have), std::vector<std::string>({"i_leuven"}));
  EXPECT_EQ(HPatchesSplit("view", have).size(), 2u);
  EXPECT_EQ(HPatchesSplit("c", have), std::vector<std::string>({"i_leuven", "v_graffiti"}));
  EXPECT_NE(testing::ErrorOf([&] { HPatchesSplit("a", have); }).find("none of its test sequences"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { HPatchesSplit("x", have); }).find("unknown HPatches split"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { EvaluateMatching(Synthetic(1, 5, true, 4)); }).find("at least two sequences"),
            std::string::npos);
}

}  // namespace
}  // namespace geodesc
