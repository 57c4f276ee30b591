#include "retrieval/vlad.h"

#include <gtest/gtest.h>

#include <set>

#include "support/error_of.h"
#include "support/random_descriptors.h"
#include "support/scoped_temp_dir.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {

FeatureSet Features(const cv::Mat& rows, DescriptorKind kind = DescriptorKind::kGeoDesc, std::string id = "m1") {
  FeatureSet f;
  f.descriptors = rows;
  f.keypoints.resize(rows.rows);
  f.kind = kind;
  f.model_id = std::move(id);
  return f;
}

// Rows near `centres` (noise of `sigma`), renormalised.
cv::Mat Around(const cv::Mat& centres, int per_centre, double sigma, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat out;
  for (int c = 0; c < centres.rows; ++c)
    for (int i = 0; i < per_centre; ++i) {
      cv::Mat noise(1, centres.cols, CV_32F);
      rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
      cv::Mat r = centres.row(c) + noise;
      out.push_back(cv::Mat(r / cv::norm(r)));
    }
  return out;
}

TEST(Vlad, CodebookFindsTheClustersAndRoundTrips) {
  const cv::Mat truth = testing::RandomUnitRows(8, 32, 3);
  VladTrainingOptions o;
  o.clusters = 8;
  VladCodebook c = TrainVladCodebook(Around(truth, 40, 0.02, 4), DescriptorKind::kGeoDesc, "m1", o);
  ASSERT_EQ(c.clusters(), 8);
  for (int t = 0; t < truth.rows; ++t) {  // every true centre has a learned one next to it
    double best = 1e9;
    for (int j = 0; j < c.clusters(); ++j) best = std::min(best, cv::norm(truth.row(t) - c.centers.row(j)));
    EXPECT_LT(best, 0.05) << t;
  }
  testing::ScopedTempDir dir;
  WriteVladCodebook(dir / "c.gdv", c);
  VladCodebook back = ReadVladCodebook(dir / "c.gdv");
  EXPECT_EQ(back.model_id, "m1");
  EXPECT_EQ(back.kind, DescriptorKind::kGeoDesc);
  EXPECT_EQ(cv::norm(back.centers - c.centers, cv::NORM_INF), 0.0);
  std::vector<uint8_t> bytes = ReadFileBytes(dir / "c.gdv");
  bytes[100] ^= 1;
  WriteFileAtomic(dir / "bad.gdv", bytes.data(), bytes.size());
  EXPECT_NE(testing::ErrorOf([&] { ReadVladCodebook(dir / "bad.gdv"); }).find("checksum"), std::string::npos);
}

TEST(Vlad, VectorsAreUnitAndNearForOverlappingImages) {
  const cv::Mat centres = testing::RandomUnitRows(16, 32, 5);
  VladTrainingOptions o;
  o.clusters = 16;
  VladCodebook c = TrainVladCodebook(Around(centres, 30, 0.1, 6), DescriptorKind::kGeoDesc, "m1", o);
  const cv::Mat scene = Around(centres.rowRange(0, 8), 20, 0.1, 7);  // one "scene": half the words
  const cv::Mat other = Around(centres.rowRange(8, 16), 20, 0.1, 8);
  cv::Mat a = VladVector(c, Features(scene.rowRange(0, 120)));
  cv::Mat b = VladVector(c, Features(scene.rowRange(40, 160)));  // overlaps a by 80 rows
  cv::Mat z = VladVector(c, Features(other));
  EXPECT_NEAR(cv::norm(a), 1.0, 1e-5);
  EXPECT_GT(a.dot(b), a.dot(z) + 0.3);
  EXPECT_EQ(cv::norm(VladVector(c, Features(cv::Mat(0, 32, CV_32F)))), 0.0);
  EXPECT_NE(testing::ErrorOf([&] { VladVector(c, Features(scene, DescriptorKind::kGeoDesc, "m2")); })
                .find("codebook was trained on geodesc model m1"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { VladVector(c, Features(scene, DescriptorKind::kSift, "")); }).find("sift"),
            std::string::npos);
}

TEST(Vlad, RetrievalPairsEachImageWithItsNearest) {
  // Two groups of three near-identical vectors: with k = 2 each image pairs within its group only.
  cv::Mat v = testing::RandomUnitRows(2, 16, 9);
  cv::Mat vectors;
  for (int g : {0, 1, 0, 1, 0, 1}) vectors.push_back(cv::Mat(v.row(g) + 0.01f * testing::RandomUnitRows(1, 16, 10 + vectors.rows)));
  for (int i = 0; i < vectors.rows; ++i) vectors.row(i) /= cv::norm(vectors.row(i));
  std::vector<std::pair<int, int>> pairs = RetrievalPairs(vectors, 2);
  std::set<std::pair<int, int>> expected = {{0, 2}, {0, 4}, {2, 4}, {1, 3}, {1, 5}, {3, 5}};
  const std::set<std::pair<int, int>> got(pairs.begin(), pairs.end());
  EXPECT_EQ(got, expected);
  EXPECT_EQ(pairs.size(), expected.size());  // no repeats
  EXPECT_EQ(RetrievalPairs(vectors, 10).size(), 15u);  // k >= n - 1: every pair
}

}  // namespace
}  // namespace geodesc
