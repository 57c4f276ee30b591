#include "dataset/scene_dataset.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "support/test_images.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {
namespace {

TEST(SceneDataset, RoundTripAndMismatchDetection) {
  std::string dir = testing::MakeTempDir("scene");
  SceneDataset s;
  s.name = "t";
  s.window_k = 12;
  s.images = {"a.jpg", "b.jpg"};
  s.records = {{0, 0, 1, 2, 3, 0.5f}, {1, 0, 4, 5, 6, 0.25f}};
  s.pairs = {{0, 1, 0.4f, false, {{0, 1, 0.3f}}}};
  s.summary = {{"patches", 2}};
  std::vector<uint8_t> pixels(2 * 1024);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<uint8_t>(i * 7);
  WriteSceneDataset(dir + "/s", s, pixels);
  SceneDataset r = ReadSceneDataset(dir + "/s");
  EXPECT_EQ(r.name, "t");
  ASSERT_EQ(r.records.size(), 2u);
  EXPECT_FLOAT_EQ(r.records[1].scale, 6);
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_FLOAT_EQ(r.pairs[0].correspondences[0].s_patch, 0.3f);
  EXPECT_EQ(r.patches->patch(1)[3], static_cast<uint8_t>((1024 + 3) * 7));
  EXPECT_EQ(r.summary["patches"], 2);
  EXPECT_DOUBLE_EQ(r.level_blur, 1.0);
  s.level_blur = 0.5;
  WriteSceneDataset(dir + "/half", s, pixels);
  EXPECT_DOUBLE_EQ(ReadSceneDataset(dir + "/half").level_blur, 0.5);
  // A patch file from another scene is refused.
  pixels[5] ^= 1;
  WriteSceneDataset(dir + "/other", s, pixels);
  std::filesystem::copy_file(dir + "/other/patches.bin", dir + "/s/patches.bin",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_THROW(ReadSceneDataset(dir + "/s"), Error);
  // A truncated index is refused.
  std::vector<uint8_t> index = ReadFileBytes(dir + "/other/index.bin");
  index.resize(index.size() - 3);
  WriteFileAtomic(dir + "/other/index.bin", index.data(), index.size());
  EXPECT_THROW(ReadSceneDataset(dir + "/other"), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace geodesc
