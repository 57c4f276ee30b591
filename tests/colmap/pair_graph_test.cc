// The verified pair graph read back from a database, and the mapper's
// min_model_size chosen from it.
#include "colmap/pair_graph.h"

#include <gtest/gtest.h>

#include "colmap/database.h"
#include "support/scoped_temp_dir.h"

namespace geodesc::colmap {
namespace {

TwoViewGeometry Verified(int inliers, int config = kUncalibrated) {
  TwoViewGeometry g;
  g.config = config;
  for (int k = 0; k < inliers; ++k) g.inlier_matches.push_back({static_cast<uint32_t>(k), static_cast<uint32_t>(k)});
  return g;
}

TEST(VerifiedPairGraph, PartsIsolatedImagesAndTheMinModelSize) {
  testing::ScopedTempDir dir;
  const std::string path = dir / "graph.db";
  {
    Database db = Database::Create(path);
    const uint32_t c = db.AddCamera(DefaultSimpleRadialCamera(640, 480));
    for (const char* name : {"a1", "a2", "a3", "a4", "b1", "b2", "b3", "d1", "d2", "e1", "e2"}) db.AddImage(name, c);
    // Subject a: a chain of 4; subject b: 3; the pair e1-e2 alone; d1 below the mapper's 15,
    // d2 only in a degenerate geometry: both without a verified partner.
    db.WriteTwoViewGeometry(1, 2, Verified(100));
    db.WriteTwoViewGeometry(2, 3, Verified(40));
    db.WriteTwoViewGeometry(3, 4, Verified(15));
    db.WriteTwoViewGeometry(5, 6, Verified(50));
    db.WriteTwoViewGeometry(6, 7, Verified(30, kCalibrated));
    db.WriteTwoViewGeometry(10, 11, Verified(20));
    db.WriteTwoViewGeometry(1, 8, Verified(14));
    db.WriteTwoViewGeometry(5, 9, Verified(80, kDegenerate));
  }
  const VerifiedPairGraph g = ReadVerifiedPairGraph(path);
  EXPECT_EQ(g.images.size(), 11u);
  EXPECT_EQ(g.verified_pairs, 6u);
  ASSERT_EQ(g.parts.size(), 3u);
  EXPECT_EQ(g.parts[0], (std::vector<std::string>{"a1", "a2", "a3", "a4"}));
  EXPECT_EQ(g.parts[1], (std::vector<std::string>{"b1", "b2", "b3"}));
  EXPECT_EQ(g.parts[2], (std::vector<std::string>{"e1", "e2"}));
  EXPECT_EQ(g.isolated, (std::vector<std::string>{"d1", "d2"}));
  // A part of 3 to 9 images: models of 3 are kept, so every subject keeps its model.
  EXPECT_EQ(MinModelSizeFor(g), 3);
  VerifiedPairGraph one;
  one.parts = {std::vector<std::string>(7, "x")};
  EXPECT_EQ(MinModelSizeFor(one), 3);  // a model of 6 of the 7 is kept too

  VerifiedPairGraph big;
  big.parts = {std::vector<std::string>(25, "x"), std::vector<std::string>(10, "y")};
  EXPECT_EQ(MinModelSizeFor(big), 3);  // a model of 9 of the 10 is kept too (COLMAP's default drops it)
  big.parts = {{"p", "q"}};
  EXPECT_EQ(MinModelSizeFor(big), 0);  // no part of 3: COLMAP's default stands
}

}  // namespace
}  // namespace geodesc::colmap
