#include "util/binary_io.h"

#include <gtest/gtest.h>

#include "dataset/scene_dataset.h"
#include "support/scoped_temp_dir.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {

TEST(ByteReader, ReadsAndRefusesToReadPastTheEnd) {
  const uint8_t data[6] = {1, 0, 0, 0, 2, 3};
  ByteReader r(data, sizeof(data), "x.bin");
  EXPECT_EQ(r.Get<uint32_t>(), 1u);
  EXPECT_EQ(r.remaining(), 2u);
  try {
    r.Get<uint32_t>();
    FAIL() << "read past the end";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.bin: truncated file"), std::string::npos) << e.what();
  }
}

// Zero-byte reads into an empty vector (data() == nullptr) must not reach
// memcpy: undefined behaviour, reported by UBSan in the sanitizer build.
// Found by fuzzing (fuzz/regressions/scene_index/empty-record-table.bin).
TEST(ByteReader, ZeroByteReadIntoNothing) {
  const uint8_t data[1] = {9};
  ByteReader r(data, 1, "x.bin");
  std::vector<uint8_t> none;
  r.Read(none.data(), 0);
  EXPECT_EQ(r.pos(), 0u);
}

TEST(SceneIndex, EmptySceneRoundTrips) {
  testing::ScopedTempDir dir;
  SceneDataset s;
  s.name = "empty";
  s.images = {"a.png"};
  s.window_k = 12;
  s.pairs.push_back({0, 0, 0.5f, false, {}});  // a pair without correspondences
  WriteSceneDataset(dir.path(), s, {});
  SceneDataset r = ReadSceneDataset(dir.path());
  EXPECT_EQ(r.records.size(), 0u);
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_TRUE(r.pairs[0].correspondences.empty());
  EXPECT_EQ(r.patches->size(), 0u);
}

}  // namespace
}  // namespace geodesc
