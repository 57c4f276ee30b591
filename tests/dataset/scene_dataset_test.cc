// Prepared scene files: version 1 (patches and match sets) reads as it always
// did, version 2 adds patch planes, keypoint frames and wide crops, and what a
// version 1 scene lacks is a one-line error naming the file.
#include "dataset/scene_dataset.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstring>
#include <filesystem>

#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "util/atomic_file.h"
#include "util/binary_io.h"
#include "util/checksum.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

SceneDataset SmallScene() {
  SceneDataset s;
  s.name = "small";
  s.window_k = 21.2;
  s.images = {"a.jpg", "b.jpg"};
  s.records = {{0, 0, 10, 20, 2, 0.5f}, {1, 0, 14, 22, 2.5f, 0.25f}, {0, 1, 40, 30, 3, -1}};
  s.pairs = {{0, 1, 0.4f, false, {{0, 1, 0.3f}}}};
  return s;
}

std::vector<uint8_t> Pixels(size_t count, int size, int seed) {
  std::vector<uint8_t> p(count * size * size);
  for (size_t i = 0; i < p.size(); ++i) p[i] = static_cast<uint8_t>(i * 7 + seed);
  return p;
}

// index.bin of version 1 assembled by hand from the documented layout.
std::vector<uint8_t> VersionOneIndex(const std::string& json, const SceneDataset& s) {
  ByteWriter w;
  w.Append("GDINDEX\1", 8);
  w.Put<uint32_t>(1);
  w.Put<uint32_t>(static_cast<uint32_t>(json.size()));
  w.Append(json.data(), json.size());
  w.Put<uint64_t>(s.records.size());
  for (const PatchRecord& r : s.records) {
    w.Put(r.image); w.Put(r.point); w.Put(r.x); w.Put(r.y); w.Put(r.scale); w.Put(r.orientation);
  }
  w.Put<uint64_t>(s.pairs.size());
  for (const ImagePairSet& p : s.pairs) {
    w.Put(p.image_a); w.Put(p.image_b); w.Put(p.s_image); w.Put<uint32_t>(p.too_similar);
    w.Put<uint64_t>(p.correspondences.size());
    for (const Correspondence& c : p.correspondences) { w.Put(c.patch_a); w.Put(c.patch_b); w.Put(c.s_patch); }
  }
  w.Put(Fnv1a64(w.bytes().data(), w.size()));
  return w.bytes();
}

std::vector<uint8_t> PatchFile(const std::vector<uint8_t>& pixels, uint32_t count) {
  ByteWriter w;
  w.Append("GDPATCH\1", 8);
  w.Put<uint32_t>(1);
  w.Put<uint32_t>(count);
  w.Put<uint32_t>(32);
  w.Put<uint32_t>(0);
  w.Put(Fnv1a64(pixels.data(), pixels.size()));
  w.PadTo(64);
  w.Append(pixels.data(), pixels.size());
  return w.bytes();
}

void ExpectOneLine(const std::string& message, const std::string& names) {
  EXPECT_NE(message.find(names), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

// A scene prepared before version 2, from the bytes the format documents:
// read exactly as before, and without planes or crops for a frame trainer.
TEST(SceneDatasetVersions, VersionOneStillReads) {
  testing::ScopedTempDir dir;
  const SceneDataset s = SmallScene();
  const std::vector<uint8_t> pixels = Pixels(3, 32, 1);
  const std::string json = R"({"images":["a.jpg","b.jpg"],"name":"small","pairs":1,"patch_checksum":)" +
                           std::to_string(Fnv1a64(pixels.data(), pixels.size())) +
                           R"(,"patch_count":3,"window_k":21.2})";  // before level_blur was recorded
  fs::create_directories(dir / "v1");
  const std::vector<uint8_t> index = VersionOneIndex(json, s), patches = PatchFile(pixels, 3);
  WriteFileAtomic(dir / "v1/index.bin", index.data(), index.size());
  WriteFileAtomic(dir / "v1/patches.bin", patches.data(), patches.size());
  const SceneDataset r = ReadSceneDataset(dir / "v1");
  EXPECT_EQ(r.version, 1u);
  EXPECT_EQ(r.name, "small");
  EXPECT_DOUBLE_EQ(r.level_blur, 1.0);
  ASSERT_EQ(r.records.size(), 3u);
  EXPECT_FLOAT_EQ(r.records[1].x, 14);
  EXPECT_FLOAT_EQ(r.records[2].orientation, -1);
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_FLOAT_EQ(r.pairs[0].correspondences[0].s_patch, 0.3f);
  EXPECT_EQ(r.patches->patch(2)[5], pixels[2 * 1024 + 5]);
  EXPECT_TRUE(r.geometry.empty());
  EXPECT_EQ(r.crop_size, 0);
  ExpectOneLine(testing::ErrorOf([&] { RequirePatchGeometry(r); }), dir / "v1/index.bin");
  EXPECT_NE(testing::ErrorOf([&] { RequirePatchGeometry(r); }).find("version 1"), std::string::npos);
  ExpectOneLine(testing::ErrorOf([&] { OpenWideCrops(r); }), dir / "v1/index.bin");
  ExpectOneLine(testing::ErrorOf([&] { RelativeImageAffine(r, 0, 1); }), dir / "v1/index.bin");

  // A scene without geometry is still written as version 1, byte for byte.
  WriteSceneDataset(dir / "w", s, pixels);
  const std::vector<uint8_t> written = ReadFileBytes(dir / "w/index.bin");
  uint32_t json_bytes;
  std::memcpy(&json_bytes, written.data() + 12, 4);
  const std::string written_json(reinterpret_cast<const char*>(written.data()) + 16, json_bytes);
  EXPECT_EQ(written, VersionOneIndex(written_json, s));
  EXPECT_EQ(ReadFileBytes(dir / "w/patches.bin"), patches);
  EXPECT_FALSE(fs::exists(dir / "w/crops.bin"));
}

TEST(SceneDatasetVersions, VersionTwoKeepsPlanesFramesAndCrops) {
  testing::ScopedTempDir dir;
  SceneDataset s = SmallScene();
  // Patch 1's image is patch 0's turned by 30 degrees and stretched 1.5 times along x.
  const Eigen::Matrix2d plane0 = (Eigen::Matrix2d() << 800, 20, -10, 780).finished();
  const Eigen::Matrix2d image01 =
      Eigen::Vector2d(1.5, 1).asDiagonal() * Eigen::Rotation2Dd(30 * M_PI / 180).toRotationMatrix();
  const Eigen::Matrix2d plane1 = image01 * plane0;
  auto geometry = [](const Eigen::Matrix2d& J, const Eigen::Matrix2d& F) {
    PatchGeometry g{};
    for (int e = 0; e < 4; ++e) {
      g.plane[e] = static_cast<float>(J(e / 2, e % 2));
      g.frame[e] = static_cast<float>(F(e / 2, e % 2));
    }
    return g;
  };
  const Eigen::Matrix2d frame0 = 2 * Eigen::Rotation2Dd(0.5).toRotationMatrix();
  const Eigen::Matrix2d frame1 = 2.5 * Eigen::Rotation2Dd(0.25).toRotationMatrix();
  s.geometry = {geometry(plane0, frame0), geometry(plane1, frame1), geometry(Eigen::Matrix2d::Zero(), frame0)};
  s.crop_size = 8;
  s.crop_span = std::sqrt(2.0);
  s.crop_blur = 0.25;
  const std::vector<uint8_t> pixels = Pixels(3, 32, 1), crops = Pixels(3, 8, 2);
  WriteSceneDataset(dir / "v2", s, pixels, crops);
  const SceneDataset r = ReadSceneDataset(dir / "v2");
  EXPECT_EQ(r.version, 2u);
  ASSERT_EQ(r.geometry.size(), 3u);
  EXPECT_EQ(r.crop_size, 8);
  EXPECT_DOUBLE_EQ(r.crop_span, std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(r.crop_blur, 0.25);
  RequirePatchGeometry(r);
  // float32 entries: relative error about 1e-7.
  EXPECT_LT((RelativeImageAffine(r, 0, 1) - image01).norm(), 1e-5);
  EXPECT_LT((RelativeImageAffine(r, 1, 0) - image01.inverse()).norm(), 1e-5);
  EXPECT_LT((RelativePatchAffine(r, 0, 1) - frame1.inverse() * image01 * frame0).norm(), 1e-5);
  ExpectOneLine(testing::ErrorOf([&] { RelativeImageAffine(r, 0, 2); }), "different points");
  EXPECT_EQ(r.patches->patch(1)[0], pixels[1024]);  // the 32x32 patches as ever
  std::shared_ptr<PatchArray> wide = OpenWideCrops(r);
  ASSERT_EQ(wide->size(), 3u);
  EXPECT_EQ(wide->patch_size(), 8);
  EXPECT_EQ(wide->patch(2)[63], crops[3 * 64 - 1]);

  // crops.bin of another scene, or none, is refused by name; the descriptor's data still reads.
  WriteSceneDataset(dir / "other", s, pixels, Pixels(3, 8, 3));
  fs::copy_file(dir / "other/crops.bin", dir / "v2/crops.bin", fs::copy_options::overwrite_existing);
  ExpectOneLine(testing::ErrorOf([&] { OpenWideCrops(r); }), dir / "v2/crops.bin");
  fs::remove(dir / "v2/crops.bin");
  ExpectOneLine(testing::ErrorOf([&] { OpenWideCrops(ReadSceneDataset(dir / "v2")); }), dir / "v2/crops.bin");
  // Planes without crops: crops.bin of an earlier run is removed, and asking for crops names the index.
  s.crop_size = 0;
  WriteSceneDataset(dir / "other", s, pixels);
  EXPECT_FALSE(fs::exists(dir / "other/crops.bin"));
  const SceneDataset planes_only = ReadSceneDataset(dir / "other");
  EXPECT_EQ(planes_only.version, 2u);
  RequirePatchGeometry(planes_only);
  ExpectOneLine(testing::ErrorOf([&] { OpenWideCrops(planes_only); }), dir / "other/index.bin");
}

TEST(SceneDatasetVersions, BadGeometryIsRefused) {
  testing::ScopedTempDir dir;
  SceneDataset s = SmallScene();
  s.geometry.assign(3, PatchGeometry{{1, 0, 0, 1}, {2, 0, 0, 2}, 0});
  s.geometry[1].plane[2] = std::nanf("");
  ExpectOneLine(testing::ErrorOf([&] { WriteSceneDataset(dir.path(), s, Pixels(3, 32, 0)); }), "non-finite");
  s.geometry.resize(2);
  ExpectOneLine(testing::ErrorOf([&] { WriteSceneDataset(dir.path(), s, Pixels(3, 32, 0)); }), "geometry count");
  s.geometry.assign(3, PatchGeometry{{1, 0, 0, 1}, {2, 0, 0, 2}, 0});
  s.crop_size = 7;
  ExpectOneLine(testing::ErrorOf([&] { WriteSceneDataset(dir.path(), s, Pixels(3, 32, 0), Pixels(3, 7, 0)); }),
                "crop size");
  s.crop_size = 8;  // crops without their blur
  ExpectOneLine(testing::ErrorOf([&] { WriteSceneDataset(dir.path(), s, Pixels(3, 32, 0), Pixels(3, 8, 0)); }),
                "blur");
  // A flipped frame in a file (its checksum made right) is refused when read.
  s.crop_size = 0;
  WriteSceneDataset(dir.path(), s, Pixels(3, 32, 0));
  std::vector<uint8_t> index = ReadFileBytes(dir / "index.bin");
  const float flipped = -2;
  std::memcpy(index.data() + index.size() - 8 - 36 + 16, &flipped, 4);  // the last patch's frame[0]
  const uint64_t sum = Fnv1a64(index.data(), index.size() - 8);
  std::memcpy(index.data() + index.size() - 8, &sum, 8);
  ExpectOneLine(testing::ErrorOf([&] { ParseSceneIndex(index.data(), index.size(), "x/index.bin"); }),
                "x/index.bin: non-finite patch geometry or a degenerate keypoint frame");
}

}  // namespace
}  // namespace geodesc
