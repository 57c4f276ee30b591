#include "matching/match_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>

#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {

std::vector<PairMatches> Example() {
  return {{"a.jpg", "b.jpg", {{0, 3, 0.25f}, {7, 1, 0.5f}}}, {"a.jpg", "sub-c.png", {}}};
}

TEST(MatchFile, RoundTripsPairsNamesAndMatches) {
  testing::ScopedTempDir dir;
  WriteMatchFile(dir / "m.gdmatches", Example());
  std::vector<PairMatches> back = ReadMatchFile(dir / "m.gdmatches");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].name0, "a.jpg");
  EXPECT_EQ(back[0].name1, "b.jpg");
  ASSERT_EQ(back[0].matches.size(), 2u);
  EXPECT_EQ(back[0].matches[1].a, 7u);
  EXPECT_EQ(back[0].matches[1].b, 1u);
  EXPECT_FLOAT_EQ(back[0].matches[1].distance, 0.5f);
  EXPECT_EQ(back[1].name1, "sub-c.png");
  EXPECT_TRUE(back[1].matches.empty());
}

TEST(MatchFile, RefusesDamagedTruncatedAndForeignFiles) {
  testing::ScopedTempDir dir;
  WriteMatchFile(dir / "m.gdmatches", Example());
  std::vector<uint8_t> bytes = ReadFileBytes(dir / "m.gdmatches");
  std::vector<uint8_t> flipped = bytes;
  flipped[30] ^= 1;
  EXPECT_NE(testing::ErrorOf([&] { ParseMatchFile(flipped.data(), flipped.size(), "x"); }).find("checksum"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { ParseMatchFile(bytes.data(), 12, "x"); }).find("not a geodesc match file"),
            std::string::npos);
  const std::string text = "GDFEAT not matches at all";
  EXPECT_NE(testing::ErrorOf([&] {
              ParseMatchFile(reinterpret_cast<const uint8_t*>(text.data()), text.size(), "x");
            }).find("not a geodesc match file"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { ReadMatchFile(dir / "missing.gdmatches"); }).find("missing.gdmatches"),
            std::string::npos);
}

TEST(MatchFile, RefusesNonFiniteDistances) {
  testing::ScopedTempDir dir;
  WriteMatchFile(dir / "m.gdmatches", {{"a.jpg", "b.jpg", {{0, 3, std::numeric_limits<float>::quiet_NaN()}}}});
  EXPECT_NE(testing::ErrorOf([&] { ReadMatchFile(dir / "m.gdmatches"); }).find("a.jpg b.jpg holds a non-finite"),
            std::string::npos);
}

}  // namespace
}  // namespace geodesc
