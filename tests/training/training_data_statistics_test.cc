// Training-data measurements on two scenes built with known answers: which
// rows overlap, how the sets are spread over the scenes, the sharpness.
#include "training/training_data_statistics.h"

#include <gtest/gtest.h>

#include "support/error_of.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {

// 64 tracks seen in `images` images, on a 100 px grid at sigma 2, except that
// tracks 1 and 3 sit 3 px and 1 px from tracks 0 and 2 (within 4 and 1 sigma).
// Patches: a one-pixel checkerboard (sharpness 64) or flat (0).
SceneDataset Scene(const std::string& dir, const std::string& name, int images, bool checker) {
  SceneDataset s;
  s.name = name;
  s.window_k = 12;
  std::vector<uint8_t> pixels;
  std::vector<std::vector<uint32_t>> patch(64);
  for (int i = 0; i < images; ++i) {
    s.images.push_back("img" + std::to_string(i));
    for (uint32_t t = 0; t < 64; ++t) {
      float x = 100.0f * static_cast<float>(t % 8), y = 100.0f * static_cast<float>(t / 8);
      if (t == 1) x = 3, y = 0;
      if (t == 3) x = 201, y = 0;
      patch[t].push_back(static_cast<uint32_t>(s.records.size()));
      s.records.push_back({static_cast<uint32_t>(i), t, x, y, 2.0f, 0});
      for (int r = 0; r < 32; ++r)
        for (int c = 0; c < 32; ++c) pixels.push_back(checker ? ((r + c) % 2 ? 200 : 50) : 90);
    }
  }
  for (int i = 0; i < images; ++i)
    for (int j = i + 1; j < images; ++j) {
      ImagePairSet p{static_cast<uint32_t>(i), static_cast<uint32_t>(j), 0.5f, false, {}};
      for (int t = 0; t < 64; ++t) p.correspondences.push_back({patch[t][i], patch[t][j], 0.5f});
      s.pairs.push_back(p);
    }
  WriteSceneDataset(dir, s, pixels);
  return ReadSceneDataset(dir);
}

TEST(TrainingDataStatistics, KnownOverlapsSharesAndSharpness) {
  testing::ScopedTempDir tmp;
  std::vector<SceneDataset> scenes{Scene(tmp / "a", "a", 2, true), Scene(tmp / "b", "b", 3, false)};
  TrainingDataStatisticsOptions o;
  o.sets = 400;
  const TrainingDataStatistics st = MeasureTrainingData(scenes, o);
  // Every set is all 64 tracks of one pair: rows 0-3 within 4 sigma, rows 2-3 within 1.
  EXPECT_EQ(st.rows, 400u * 64u);
  EXPECT_DOUBLE_EQ(st.rows_overlapping_4_sigma, 4.0 / 64);
  EXPECT_DOUBLE_EQ(st.rows_overlapping_1_sigma, 2.0 / 64);
  ASSERT_EQ(st.scenes.size(), 2u);
  EXPECT_DOUBLE_EQ(st.scenes[0].patches, 128.0 / 320);
  EXPECT_DOUBLE_EQ(st.scenes[0].eligible_pairs, 0.25);  // 1 pair of 4
  EXPECT_NEAR(st.scenes[0].sets_uniform, 0.25, 0.06);
  EXPECT_NEAR(st.scenes[0].sets_balanced, 0.5, 0.07);
  EXPECT_NEAR(st.scenes[0].sets_uniform + st.scenes[1].sets_uniform, 1.0, 1e-9);
  // 40 % of the patches are checkerboards.
  EXPECT_NEAR(st.sharpness_mean, 0.4 * 64, 2.0);
  EXPECT_EQ(st.ToJson().at("scenes").size(), 2u);
}

TEST(TrainingDataStatistics, BadOptions) {
  TrainingDataStatisticsOptions o;
  o.sets = 0;
  EXPECT_NE(testing::ErrorOf([&] { MeasureTrainingData({}, o); }).find("must be positive"), std::string::npos);
  o.sets = 1;
  EXPECT_NE(testing::ErrorOf([&] { MeasureTrainingData({}, o); }).find("no scenes"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
