#include "features/feature_file.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "support/error_of.h"
#include "support/test_images.h"
#include "util/atomic_file.h"
#include "util/checksum.h"
#include "util/error.h"

namespace geodesc {
namespace {

FeatureSet Sample(bool quantized) {
  FeatureSet f;
  f.image_width = 640;
  f.image_height = 480;
  f.kind = quantized ? DescriptorKind::kGeoDesc : DescriptorKind::kSift;
  f.model_id = quantized ? "abc123" : "";
  for (int i = 0; i < 5; ++i) f.keypoints.push_back({1.0f * i, 2.0f * i, 1.5f + i, 0.1f * i, 0.01f * i, i});
  f.descriptors = cv::Mat(5, 128, quantized ? CV_8U : CV_32F);
  cv::randu(f.descriptors, 0, quantized ? 255 : 1);
  return f;
}

class FeatureFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("gdf"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(FeatureFileTest, RoundTripFloatAndUint8) {
  for (bool q : {false, true}) {
    FeatureSet f = Sample(q);
    std::string path = dir_ + "/a.gdf";
    WriteFeatureFile(path, f);
    EXPECT_TRUE(IsFeatureFile(path));
    FeatureSet g = ReadFeatureFile(path);
    EXPECT_EQ(g.image_width, 640);
    EXPECT_EQ(g.kind, f.kind);
    EXPECT_EQ(g.model_id, f.model_id);
    ASSERT_EQ(g.size(), 5u);
    EXPECT_EQ(g.keypoints[3].octave, 3);
    EXPECT_FLOAT_EQ(g.keypoints[4].scale, 5.5f);
    EXPECT_EQ(cv::norm(f.descriptors, g.descriptors, cv::NORM_INF), 0.0);
    // The documented layout: keypoints at byte 128, descriptors right after.
    std::vector<uint8_t> bytes = ReadFileBytes(path);
    float x;
    std::memcpy(&x, bytes.data() + 128 + 24 * 2, 4);
    EXPECT_FLOAT_EQ(x, 2.0f);
    EXPECT_EQ(bytes.size(), 128 + 5 * 24 + 5 * 128 * (q ? 1 : 4) + 8u);
  }
}

// The model's calibrated ratio travels with the features, so that matching
// feature files uses the ratio that matching the images would.
TEST_F(FeatureFileTest, CarriesTheModelsRatio) {
  FeatureSet f = Sample(true);
  f.model_ratio = 0.824f;
  WriteFeatureFile(dir_ + "/r.gdf", f);
  EXPECT_FLOAT_EQ(ReadFeatureFile(dir_ + "/r.gdf").model_ratio, 0.824f);
  f.model_ratio = 0;  // unknown, as in files written before the field
  WriteFeatureFile(dir_ + "/u.gdf", f);
  EXPECT_EQ(ReadFeatureFile(dir_ + "/u.gdf").model_ratio, 0.0f);
}

// How the patches were described travels too, so that pooled and plain
// features of one model are told apart; files from before the field (zeros)
// read as one window without affine shapes.
TEST_F(FeatureFileTest, CarriesHowThePatchesWereDescribed) {
  FeatureSet f = Sample(true);
  f.description = {5, 0.25f, true};
  const std::string path = dir_ + "/d.gdf";
  WriteFeatureFile(path, f);
  const DescriptionSettings read = ReadFeatureFile(path).description;
  EXPECT_EQ(read, f.description);
  EXPECT_EQ(read.Name(), "5 windows 2^0.25 apart, affine shapes");

  std::vector<uint8_t> bytes = ReadFileBytes(path);
  const auto rewrite = [&](const std::vector<uint8_t>& b) {
    std::vector<uint8_t> c = b;
    const uint64_t sum = Fnv1a64(c.data(), c.size() - 8);
    std::memcpy(c.data() + c.size() - 8, &sum, 8);
    WriteFileAtomic(path, c.data(), c.size());
  };
  std::fill(bytes.begin() + 40, bytes.begin() + 52, 0);  // an older file's reserved bytes
  rewrite(bytes);
  EXPECT_EQ(ReadFeatureFile(path).description, DescriptionSettings{});
  EXPECT_EQ(DescriptionSettings{}.Name(), "one window");

  std::vector<uint8_t> odd = bytes;
  odd[40] = 3;  // three windows and no step
  rewrite(odd);
  EXPECT_THROW(ReadFeatureFile(path), Error);
  odd = bytes;
  odd[48] = 2;  // a flag this build does not know
  rewrite(odd);
  EXPECT_THROW(ReadFeatureFile(path), Error);
}

TEST(FeatureDirectory, ListsTheImagesOfItsFeatureFilesSorted) {
  const std::string dir = testing::MakeTempDir("gdfdir");
  for (const char* name : {"b.jpg", "a.png", "c.JPG"}) WriteFeatureFile(dir + "/" + name + ".gdf", Sample(false));
  std::ofstream(dir + "/notes.txt") << "not a feature file";
  EXPECT_EQ(FeatureDirectoryImages(dir), (std::vector<std::string>{"a.png", "b.jpg", "c.JPG"}));
  std::filesystem::remove_all(dir);
  EXPECT_THROW(FeatureDirectoryImages(dir), Error);
}

TEST_F(FeatureFileTest, EmptySetRoundTrips) {
  FeatureSet f;
  f.kind = DescriptorKind::kSift;
  WriteFeatureFile(dir_ + "/e.gdf", f);
  EXPECT_EQ(ReadFeatureFile(dir_ + "/e.gdf").size(), 0u);
}

TEST_F(FeatureFileTest, DamagedFilesAreClearErrors) {
  std::string path = dir_ + "/a.gdf";
  WriteFeatureFile(path, Sample(false));
  std::vector<uint8_t> bytes = ReadFileBytes(path);
  auto expect_error = [&](std::vector<uint8_t> b, const std::string& what) {
    try {
      ParseFeatureFile(b.data(), b.size(), "x.gdf");
      FAIL() << "no error for " << what;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("x.gdf"), std::string::npos) << e.what();
    }
  };
  expect_error(std::vector<uint8_t>(bytes.begin(), bytes.begin() + 100), "truncated header");
  expect_error(std::vector<uint8_t>(bytes.begin(), bytes.end() - 9), "truncated body");
  std::vector<uint8_t> flipped = bytes;
  flipped[300] ^= 1;
  expect_error(flipped, "checksum");
  std::vector<uint8_t> magic = bytes;
  magic[0] = 'X';
  expect_error(magic, "magic");
  std::vector<uint8_t> version = bytes;
  version[8] = 9;
  expect_error(version, "version");
  EXPECT_THROW(ReadFeatureFile(dir_ + "/missing.gdf"), Error);
}

// Re-seals `bytes` after an edit: the checksum is then no defence.
void Reseal(std::vector<uint8_t>* bytes) {
  const uint64_t sum = Fnv1a64(bytes->data(), bytes->size() - 8);
  std::memcpy(bytes->data() + bytes->size() - 8, &sum, 8);
}

// One NaN or infinite descriptor value wipes out matching (matcher.h): refused
// by the reader even under a valid checksum, and never written.
TEST_F(FeatureFileTest, NonFiniteDescriptorsAreRefused) {
  const std::string path = dir_ + "/a.gdf";
  FeatureSet f = Sample(false);
  WriteFeatureFile(path, f);
  const std::vector<uint8_t> bytes = ReadFileBytes(path);
  const size_t descriptors = 128 + f.size() * 24;
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::infinity()}) {
    std::vector<uint8_t> b = bytes;
    std::memcpy(b.data() + descriptors + (3 * 128 + 5) * 4, &bad, 4);  // row 3
    Reseal(&b);
    const std::string e = testing::ErrorOf([&] { ParseFeatureFile(b.data(), b.size(), "x.gdf"); });
    EXPECT_NE(e.find("x.gdf: descriptor 3 holds a non-finite value"), std::string::npos) << e;
  }
  f.descriptors.at<float>(2, 0) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(testing::ErrorOf([&] { WriteFeatureFile(dir_ + "/nan.gdf", f); }).find("non-finite"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/nan.gdf"));
}

// Model ids are printed and compared as text: bytes that are not are a damaged file.
TEST_F(FeatureFileTest, BinaryModelIdIsRefused) {
  const std::string path = dir_ + "/a.gdf";
  WriteFeatureFile(path, Sample(true));
  std::vector<uint8_t> b = ReadFileBytes(path);
  b[64 + 2] = 0x07;  // inside "abc123"
  Reseal(&b);
  const std::string e = testing::ErrorOf([&] { ParseFeatureFile(b.data(), b.size(), "x.gdf"); });
  EXPECT_NE(e.find("x.gdf: model id is not printable text"), std::string::npos) << e;
}

// A .gdf is read as a feature file by name, so an empty or damaged one is
// refused as one (not as an unreadable image or model file).
TEST_F(FeatureFileTest, EmptyOrForeignGdfIsAFeatureFileError) {
  WriteFileAtomic(dir_ + "/empty.gdf", std::string());
  WriteFileAtomic(dir_ + "/text.gdf", std::string("not features at all"));
  EXPECT_TRUE(IsFeatureFile(dir_ + "/empty.gdf"));
  EXPECT_TRUE(IsFeatureFile(dir_ + "/text.gdf"));
  EXPECT_FALSE(IsFeatureFile(dir_ + "/text.png"));
  EXPECT_NE(testing::ErrorOf([&] { ReadFeatureFile(dir_ + "/empty.gdf"); }).find("empty.gdf: empty file"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { ReadFeatureFile(dir_ + "/text.gdf"); }).find("bad magic"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
