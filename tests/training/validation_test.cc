#include "training/validation.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "support/test_images.h"
#include "support/tiny_scene.h"
#include "util/error.h"

namespace geodesc {
namespace {

class ValidationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("validation");
    testing::WriteTinyScene(dir_ + "/a", "a", 40, 3, 1);
    testing::WriteTinyScene(dir_ + "/b", "b", 30, 4, 2);
    scenes_ = {ReadSceneDataset(dir_ + "/a"), ReadSceneDataset(dir_ + "/b")};
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  uint32_t Track(const PatchRef& r) const { return r.scene * 1000 + scenes_[r.scene].records[r.patch].point; }

  // One-hot descriptor per track: a perfect descriptor.
  cv::Mat PerfectDescriptors(const std::vector<PatchRef>& refs) const {
    cv::Mat d(static_cast<int>(refs.size()), 128, CV_32F, cv::Scalar(0));
    for (size_t i = 0; i < refs.size(); ++i) {
      const PatchRef& r = refs[i];
      d.at<float>(static_cast<int>(i), static_cast<int>(r.scene * 40 + scenes_[r.scene].records[r.patch].point)) = 1;
    }
    return d;
  }

  std::string dir_;
  std::vector<SceneDataset> scenes_;
};

TEST_F(ValidationTest, NegativesNeverShareATrackAndPositivesAlwaysDo) {
  for (uint64_t seed : {1, 2, 3}) {
    ValidationSet set = MakeValidationSet(&scenes_, 8, seed);
    ASSERT_EQ(set.positives.size(), 70u);  // every track once
    ASSERT_EQ(set.negatives.size(), 70u);
    for (size_t i = 0; i < set.positives.size(); ++i) {
      EXPECT_EQ(Track(set.positives.a[i]), Track(set.positives.b[i]));
      EXPECT_NE(Track(set.negatives.a[i]), Track(set.negatives.b[i]));
    }
    EXPECT_EQ(set.sets.num_sets, 32);
    EXPECT_EQ(set.sets.set_size, 8);
  }
}

TEST_F(ValidationTest, PerfectDescriptorScoresPerfectly) {
  ValidationSet set = MakeValidationSet(&scenes_, 8, 1);
  ValidationDistances d;
  ValidationMetrics m = Validate(set, [&](const std::vector<PatchRef>& r) { return PerfectDescriptors(r); }, &d);
  EXPECT_DOUBLE_EQ(m.fpr95, 0.0);
  EXPECT_DOUBLE_EQ(m.fpr95_similar, 0.0);
  EXPECT_DOUBLE_EQ(m.fpr95_matchset, 0.0);
  EXPECT_EQ(m.matchset_negatives, 32 * 8 * 7);
  EXPECT_DOUBLE_EQ(m.matchset_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(m.average_precision, 1.0);
  EXPECT_DOUBLE_EQ(m.far_positives, 0.0);
  // S_patch is 0.1 * (t % 10) in the tiny scene: the pairs with t % 10 >= 5 are "similar".
  EXPECT_GT(m.similar_positives, 0);
  EXPECT_LT(m.similar_positives, static_cast<int>(set.sets.size()));
  EXPECT_EQ(d.similar_positives.size(), static_cast<size_t>(m.similar_positives));
  for (float v : d.negatives) EXPECT_NEAR(v, std::sqrt(2.0f), 1e-6f);
}

TEST_F(ValidationTest, ConstantDescriptorScoresAtChance) {
  ValidationSet set = MakeValidationSet(&scenes_, 8, 1);
  ValidationMetrics m = Validate(set, [](const std::vector<PatchRef>& r) {
    cv::Mat d(static_cast<int>(r.size()), 128, CV_32F, cv::Scalar(0));
    d.col(0).setTo(1);
    return d;
  });
  EXPECT_DOUBLE_EQ(m.fpr95, 1.0);                   // every negative as close as every positive
  EXPECT_DOUBLE_EQ(m.fpr95_matchset, 1.0);
  EXPECT_DOUBLE_EQ(m.matchset_accuracy, 1.0 / 8);   // ties: the first candidate wins
  double ap = 0;  // all tied, negatives ranked first: hit h at rank 70 + h
  for (int h = 1; h <= 70; ++h) ap += h / (70.0 + h) / 70;
  EXPECT_NEAR(m.average_precision, ap, 1e-9);
}

TEST_F(ValidationTest, WrongShapeIsAnError) {
  ValidationSet set = MakeValidationSet(&scenes_, 8, 1);
  EXPECT_THROW(Validate(set, [](const std::vector<PatchRef>&) { return cv::Mat(3, 128, CV_32F); }), Error);
}

// Floyd's algorithm gives a uniform subset in a biased order; two draws used
// to put the same track in the same slot about a third of the time, which made
// a tenth of the validation "negatives" real matches.
TEST_F(ValidationTest, RandomBatchOrderCarriesNoInformation) {
  BatchSampler sampler(&scenes_, true);
  std::mt19937_64 rng(5);
  int same = 0, total = 0;
  for (int k = 0; k < 20; ++k) {
    PairBatch x = sampler.Random(50, rng), y = sampler.Random(50, rng);
    for (size_t i = 0; i < x.size(); ++i, ++total) same += Track(x.a[i]) == Track(y.a[i]);
  }
  EXPECT_LT(static_cast<double>(same) / total, 0.06);  // chance: 1/70
}

}  // namespace
}  // namespace geodesc
