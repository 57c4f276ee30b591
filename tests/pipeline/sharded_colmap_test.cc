// Sharded extraction, sharded matching and the merge give the database that
// colmap-export writes in one process, and a re-run redoes only what is missing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "colmap/database.h"
#include "features/feature_file.h"
#include "image/image_io.h"
#include "matching/match_file.h"
#include "pipeline/colmap_export.h"
#include "pipeline/colmap_merge.h"
#include "pipeline/feature_directory.h"
#include "pipeline/pair_matching.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "support/synthetic_scene.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

class ShardedColmap : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::SyntheticSceneOptions o;
    o.num_views = 5;
    o.width = 320;
    o.height = 240;
    o.focal = 250;
    testing::WriteSceneImages(testing::RenderRoomCorner(o), dir_ / "images");
    extraction_.kind = DescriptorKind::kSift;  // fast; the code path is the same for GeoDesc
    extraction_.detector.max_keypoints = 400;
  }
  FeatureDirectoryOptions Extraction(Shard shard) const {
    FeatureDirectoryOptions o;
    o.extraction = extraction_;
    o.images = ListImages(dir_ / "images");
    o.out_dir = dir_ / "features";
    o.shard = shard;
    return o;
  }
  testing::ScopedTempDir dir_;
  ExtractionOptions extraction_;
};

// Every table row that matters to COLMAP, by id.
void ExpectSameDatabase(const std::string& a_path, const std::string& b_path) {
  colmap::Database a = colmap::Database::Open(a_path, true), b = colmap::Database::Open(b_path, true);
  std::vector<colmap::DatabaseImage> ia = a.ReadImages(), ib = b.ReadImages();
  ASSERT_EQ(ia.size(), ib.size());
  ASSERT_EQ(a.ReadCameras().size(), b.ReadCameras().size());
  for (size_t k = 0; k < ia.size(); ++k) {
    EXPECT_EQ(ia[k].name, ib[k].name);
    EXPECT_EQ(ia[k].image_id, ib[k].image_id);
    Keypoints ka = a.ReadKeypoints(ia[k].image_id), kb = b.ReadKeypoints(ib[k].image_id);
    ASSERT_EQ(ka.size(), kb.size());
    for (size_t p = 0; p < ka.size(); ++p) EXPECT_EQ(ka[p].x, kb[p].x);
    EXPECT_EQ(a.ReadDescriptors(ia[k].image_id).data, b.ReadDescriptors(ib[k].image_id).data);
  }
  std::vector<colmap::ImagePairInfo> pa = a.ListMatchedPairs(), pb = b.ListMatchedPairs();
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_GT(pa.size(), 0u);
  for (size_t k = 0; k < pa.size(); ++k) {
    EXPECT_EQ(pa[k].image_id1, pb[k].image_id1);
    EXPECT_EQ(pa[k].image_id2, pb[k].image_id2);
    colmap::FeatureMatches ma = a.ReadMatches(pa[k].image_id1, pa[k].image_id2),
                           mb = b.ReadMatches(pb[k].image_id1, pb[k].image_id2);
    EXPECT_EQ(ma, mb);
  }
}

// Plain, and with guided matching (the reconstruction path's), which must
// change the matches for the comparison to mean anything.
TEST_F(ShardedColmap, ShardsAndMergeGiveTheSingleProcessDatabase) {
  for (int k = 0; k < 2; ++k) {
    FeatureDirectoryResult r = ExtractFeatureDirectory(Extraction({k, 2}));
    EXPECT_EQ(r.assigned, k == 0 ? 3u : 2u);
    EXPECT_EQ(r.extracted, r.assigned);
  }
  size_t plain_matches = 0;
  for (bool guided : {false, true}) {
    SCOPED_TRACE(guided ? "guided" : "plain");
    const std::string tag = guided ? "guided" : "plain";
    std::vector<std::string> match_files;
    for (int k = 0; k < 3; ++k) {
      PairMatchingOptions m;
      m.features_dir = dir_ / "features";
      m.matching.ratio = 0.8f;
      m.verification.guided = guided;
      m.shard = {k, 3};
      m.cached_images = 2;  // evictions inside a shard
      match_files.push_back(dir_ / (tag + std::to_string(k) + ".gdmatches"));
      PairMatchingResult r = MatchPairsToFile(m, match_files.back());
      EXPECT_EQ(r.images, 5u);
      EXPECT_EQ(r.pairs_assigned, k == 0 ? 4u : 3u);  // 10 pairs over 3 shards
    }
    ColmapMergeOptions merge;
    merge.images_dir = dir_ / "images";
    merge.features_dir = dir_ / "features";
    merge.match_files = match_files;
    ColmapMergeResult merged = MergeIntoColmap(dir_ / (tag + "-merged.db"), merge);
    EXPECT_EQ(merged.images, 5u);

    ColmapExportOptions single;
    single.extraction = extraction_;
    single.matching.ratio = 0.8f;
    single.verification.guided = guided;
    ColmapExportResult one = ExportToColmap(dir_ / (tag + "-single.db"), dir_ / "images", single);
    EXPECT_EQ(merged.pairs, one.pairs_written);
    EXPECT_EQ(merged.matches, one.matches);
    ExpectSameDatabase(dir_ / (tag + "-merged.db"), dir_ / (tag + "-single.db"));
    if (guided) EXPECT_NE(one.matches, plain_matches);
    plain_matches = one.matches;
  }
}

TEST_F(ShardedColmap, ARerunRedoesOnlyMissingOrDamagedImages) {
  ExtractFeatureDirectory(Extraction({0, 1}));
  const std::string victim = FeatureFilePath(dir_ / "features", "view_01.png");
  const std::vector<uint8_t> before = ReadFileBytes(victim);
  fs::remove(FeatureFilePath(dir_ / "features", "view_03.png"));
  {  // a damaged file: one byte flipped in the middle
    std::fstream f(victim, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x7f');
  }
  FeatureDirectoryOptions again = Extraction({0, 1});
  again.skip_existing = true;
  FeatureDirectoryResult r = ExtractFeatureDirectory(again);
  EXPECT_EQ(r.assigned, 5u);
  EXPECT_EQ(r.kept, 3u);
  EXPECT_EQ(r.extracted, 2u);
  EXPECT_EQ(r.replaced, 1u);
  EXPECT_EQ(ReadFileBytes(victim), before);  // the same features as the first time

  // Files from another descriptor are not kept.
  FeatureDirectoryOptions rootsift = again;
  rootsift.extraction.kind = DescriptorKind::kRootSift;
  r = ExtractFeatureDirectory(rootsift);
  EXPECT_EQ(r.kept, 0u);
  EXPECT_EQ(r.extracted, 5u);
}

TEST_F(ShardedColmap, MergeRefusesMissingFeaturesAndDuplicatePairs) {
  FeatureDirectoryOptions o = Extraction({0, 1});
  ExtractFeatureDirectory(o);
  PairMatchingOptions m;
  m.features_dir = dir_ / "features";
  MatchPairsToFile(m, dir_ / "all.gdmatches");
  ColmapMergeOptions merge;
  merge.images_dir = dir_ / "images";
  merge.features_dir = dir_ / "features";
  merge.match_files = {dir_ / "all.gdmatches", dir_ / "all.gdmatches"};
  EXPECT_NE(testing::ErrorOf([&] { MergeIntoColmap(dir_ / "x.db", merge); }).find("is in"), std::string::npos);
  fs::remove(FeatureFilePath(dir_ / "features", "view_02.png"));
  merge.match_files = {dir_ / "all.gdmatches"};
  EXPECT_NE(testing::ErrorOf([&] { MergeIntoColmap(dir_ / "x.db", merge); }).find("view_02.png.gdf: missing"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "x.db"));
}

TEST_F(ShardedColmap, MatchingRefusesFeaturesOfTwoDescriptors) {
  FeatureDirectoryOptions o = Extraction({0, 1});
  ExtractFeatureDirectory(o);
  FeatureSet f = ReadFeatureFile(FeatureFilePath(dir_ / "features", "view_04.png"));
  f.kind = DescriptorKind::kRootSift;
  WriteFeatureFile(FeatureFilePath(dir_ / "features", "view_04.png"), f);
  PairMatchingOptions m;
  m.features_dir = dir_ / "features";
  EXPECT_NE(testing::ErrorOf([&] { MatchPairsToFile(m, dir_ / "m.gdmatches"); }).find("extract every image the same way"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "m.gdmatches"));
}

TEST_F(ShardedColmap, MatchingRefusesFeaturesDescribedDifferently) {
  ExtractFeatureDirectory(Extraction({0, 1}));
  FeatureSet f = ReadFeatureFile(FeatureFilePath(dir_ / "features", "view_02.png"));
  f.description = {3, 0.25f, FrameMethod::kSift};
  WriteFeatureFile(FeatureFilePath(dir_ / "features", "view_02.png"), f);
  PairMatchingOptions m;
  m.features_dir = dir_ / "features";
  const std::string error = testing::ErrorOf([&] { MatchPairsToFile(m, dir_ / "m.gdmatches"); });
  EXPECT_NE(error.find("described on 3 windows 2^0.25 apart, unlike"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(dir_ / "m.gdmatches"));
}

// --skip-existing keeps only files this extraction would write: pooled
// GeoDesc features are not reused for plain ones, nor PCA-64 ones for 128-d.
TEST_F(ShardedColmap, ARerunRedoesFilesDescribedOrProjectedDifferently) {
  FeatureDirectoryOptions plain = Extraction({0, 1});
  plain.extraction.kind = DescriptorKind::kGeoDesc;
  plain.extraction.detector.max_keypoints = 100;
  plain.skip_existing = true;
  EXPECT_EQ(ExtractFeatureDirectory(plain).extracted, 5u);
  FeatureDirectoryOptions pooled = plain;
  pooled.extraction.pooling.sizes = 3;
  FeatureDirectoryResult r = ExtractFeatureDirectory(pooled);
  EXPECT_EQ(r.kept, 0u);
  EXPECT_EQ(ReadFeatureFile(FeatureFilePath(dir_ / "features", "view_00.png")).description.pooling_windows, 3);
  EXPECT_EQ(ExtractFeatureDirectory(pooled).kept, 5u);
  FeatureDirectoryOptions compact = plain;
  compact.extraction.dims = 64;
  EXPECT_EQ(ExtractFeatureDirectory(plain).kept, 0u);
  r = ExtractFeatureDirectory(compact);
  EXPECT_EQ(r.kept, 0u);
  EXPECT_EQ(ExtractFeatureDirectory(plain).kept, 0u);
}

}  // namespace
}  // namespace geodesc
