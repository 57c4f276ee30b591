#include "features/feature_file.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "features/patch_sampler.h"
#include "support/error_of.h"
#include "support/test_images.h"
#include "util/atomic_file.h"
#include "util/binary_io.h"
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
    // The documented layout: version 2, keypoints of 36 bytes at byte 128,
    // descriptors right after.
    std::vector<uint8_t> bytes = ReadFileBytes(path);
    uint32_t version;
    std::memcpy(&version, bytes.data() + 8, 4);
    EXPECT_EQ(version, 2u);
    EXPECT_EQ(version, kFeatureFileVersion);
    float x;
    std::memcpy(&x, bytes.data() + 128 + 36 * 2, 4);
    EXPECT_FLOAT_EQ(x, 2.0f);
    EXPECT_EQ(bytes.size(), 128 + 5 * 36 + 5 * 128 * (q ? 1 : 4) + 8u);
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
// read as one window with SIFT's frames.
TEST_F(FeatureFileTest, CarriesHowThePatchesWereDescribed) {
  FeatureSet f = Sample(true);
  f.description = {5, 0.25f, FrameMethod::kBaumberg};
  const std::string path = dir_ + "/d.gdf";
  WriteFeatureFile(path, f);
  const DescriptionSettings read = ReadFeatureFile(path).description;
  EXPECT_EQ(read, f.description);
  EXPECT_EQ(read.Name(), "5 windows 2^0.25 apart, baumberg frames");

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
  odd[48] = 9;  // a frame method this build does not know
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
  const size_t descriptors = 128 + f.size() * 36;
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

// A symmetric shape of determinant 1: an ellipse of axis ratio e^2 at angle t.
void SetShape(Keypoint* kp, double e, double t) {
  const double c = std::cos(t), s = std::sin(t);
  kp->shape_xx = static_cast<float>(c * c * e + s * s / e);
  kp->shape_xy = static_cast<float>(c * s * (e - 1 / e));
  kp->shape_yy = static_cast<float>(s * s * e + c * c / e);
}

constexpr FrameMethod kAllFrameMethods[] = {FrameMethod::kSift,       FrameMethod::kUpright,    FrameMethod::kBaumberg,
                                            FrameMethod::kOriNet,     FrameMethod::kAffNet,     FrameMethod::kAffNetOriNet,
                                            FrameMethod::kOursOriNet, FrameMethod::kOursAffNet, FrameMethod::kOurs};

// Version 2 keeps each keypoint's whole affine frame, and every frame
// method, bit for bit.
TEST_F(FeatureFileTest, VersionTwoKeepsAffineShapesAndFrameMethods) {
  const std::string path = dir_ + "/s.gdf";
  for (FrameMethod m : kAllFrameMethods) {
    FeatureSet f = Sample(false);
    f.description.frames = m;
    if (IsAffine(m))
      for (size_t i = 1; i < f.size(); ++i) SetShape(&f.keypoints[i], 1.0 + 0.3 * i, 0.7 * i);
    WriteFeatureFile(path, f);
    const FeatureSet g = ReadFeatureFile(path);
    EXPECT_EQ(g.description.frames, m) << FrameMethodName(m);
    ASSERT_EQ(g.size(), f.size());
    for (size_t i = 0; i < f.size(); ++i) {
      const Keypoint &a = f.keypoints[i], &b = g.keypoints[i];
      EXPECT_EQ(b.x, a.x);
      EXPECT_EQ(b.y, a.y);
      EXPECT_EQ(b.scale, a.scale);
      EXPECT_EQ(b.orientation, a.orientation);
      EXPECT_EQ(b.response, a.response);
      EXPECT_EQ(b.octave, a.octave);
      EXPECT_EQ(b.shape_xx, a.shape_xx);
      EXPECT_EQ(b.shape_xy, a.shape_xy);
      EXPECT_EQ(b.shape_yy, a.shape_yy);
      EXPECT_EQ(b.HasAffineShape(), IsAffine(m) && i > 0);
      const PatchFrame fa = KeypointFrame(a), fb = KeypointFrame(b);
      EXPECT_EQ(fb.a, fa.a);
      EXPECT_EQ(fb.b, fa.b);
      EXPECT_EQ(fb.c, fa.c);
      EXPECT_EQ(fb.d, fa.d);
    }
    // The documented layout: the method at 48, each shape after its octave.
    const std::vector<uint8_t> bytes = ReadFileBytes(path);
    uint32_t method;
    std::memcpy(&method, bytes.data() + 48, 4);
    EXPECT_EQ(method, static_cast<uint32_t>(m));
    float shape[3];
    std::memcpy(shape, bytes.data() + 128 + 36 * 3 + 24, sizeof(shape));
    EXPECT_EQ(shape[0], f.keypoints[3].shape_xx);
    EXPECT_EQ(shape[1], f.keypoints[3].shape_xy);
    EXPECT_EQ(shape[2], f.keypoints[3].shape_yy);
  }
}

// The bytes a version 1 writer made: flags at offset 48 (bit 0: affine
// shapes) and 24-byte keypoints without the shape.
std::vector<uint8_t> VersionOneFile(const FeatureSet& f, uint32_t flags) {
  const cv::Mat& d = f.descriptors;
  const size_t n = f.keypoints.size();
  ByteWriter w;
  w.Append("GDFEAT\0\1", 8);
  w.Put<uint32_t>(1);
  w.Put<uint32_t>(static_cast<uint32_t>(n));
  w.Put<uint32_t>(d.empty() ? 128u : static_cast<uint32_t>(d.cols));
  w.Put<uint32_t>(d.type() == CV_8U ? 1u : 0u);
  w.Put<uint32_t>(static_cast<uint32_t>(f.kind));
  w.Put<uint32_t>(static_cast<uint32_t>(f.image_width));
  w.Put<uint32_t>(static_cast<uint32_t>(f.image_height));
  w.Put<float>(f.model_ratio);
  w.Put<uint32_t>(static_cast<uint32_t>(f.description.pooling_windows));
  w.Put<float>(f.description.pooling_windows > 1 ? f.description.pooling_step : 0.0f);
  w.Put<uint32_t>(flags);
  w.PadTo(64);
  w.Append(f.model_id.data(), f.model_id.size());
  w.PadTo(128);
  for (const Keypoint& kp : f.keypoints) {
    w.Put(kp.x); w.Put(kp.y); w.Put(kp.scale); w.Put(kp.orientation); w.Put(kp.response);
    w.Put(kp.octave);
  }
  if (n > 0) w.Append(d.data, d.total() * d.elemSize());
  const uint64_t sum = Fnv1a64(w.bytes().data(), w.size());
  w.Put(sum);
  return w.bytes();
}

// Files from before version 2 read as they did: the affine flag is Baumberg's
// frames (the only affine ones then), the shapes the identity (never stored).
TEST_F(FeatureFileTest, ReadsVersionOneFiles) {
  for (uint32_t flags : {0u, 1u}) {
    FeatureSet f = Sample(true);
    f.model_ratio = 0.8f;
    f.description.pooling_windows = 3;
    f.description.pooling_step = 0.25f;
    const std::vector<uint8_t> bytes = VersionOneFile(f, flags);
    ASSERT_EQ(bytes.size(), 128 + 5 * 24 + 5 * 128 + 8u);
    const FeatureSet g = ParseFeatureFile(bytes.data(), bytes.size(), "old.gdf");
    EXPECT_EQ(g.description.frames, flags ? FrameMethod::kBaumberg : FrameMethod::kSift);
    EXPECT_EQ(g.description.pooling_windows, 3);
    EXPECT_EQ(g.description.pooling_step, 0.25f);
    EXPECT_FLOAT_EQ(g.model_ratio, 0.8f);
    EXPECT_EQ(g.model_id, "abc123");
    EXPECT_EQ(g.kind, DescriptorKind::kGeoDesc);
    EXPECT_EQ(g.image_height, 480);
    ASSERT_EQ(g.size(), 5u);
    for (size_t i = 0; i < g.size(); ++i) {
      EXPECT_EQ(g.keypoints[i].x, f.keypoints[i].x);
      EXPECT_EQ(g.keypoints[i].scale, f.keypoints[i].scale);
      EXPECT_EQ(g.keypoints[i].orientation, f.keypoints[i].orientation);
      EXPECT_EQ(g.keypoints[i].octave, f.keypoints[i].octave);
      EXPECT_FALSE(g.keypoints[i].HasAffineShape());
    }
    EXPECT_EQ(cv::norm(f.descriptors, g.descriptors, cv::NORM_INF), 0.0);
    // Written again, it is a version 2 file of the same features.
    WriteFeatureFile(dir_ + "/again.gdf", g);
    EXPECT_EQ(ReadFileBytes(dir_ + "/again.gdf")[8], 2);
    EXPECT_EQ(ReadFeatureFile(dir_ + "/again.gdf").description, g.description);
  }
  std::vector<uint8_t> b = VersionOneFile(Sample(false), 2);  // a flag version 1 did not know
  const std::string e = testing::ErrorOf([&] { ParseFeatureFile(b.data(), b.size(), "old.gdf"); });
  EXPECT_NE(e.find("old.gdf: unknown description flags 2"), std::string::npos) << e;
}

TEST_F(FeatureFileTest, UnknownFrameMethodIsAOneLineError) {
  const std::string path = dir_ + "/a.gdf";
  WriteFeatureFile(path, Sample(false));
  const std::vector<uint8_t> bytes = ReadFileBytes(path);
  for (uint32_t bad : {9u, 0xffffffffu}) {
    std::vector<uint8_t> b = bytes;
    std::memcpy(b.data() + 48, &bad, 4);
    Reseal(&b);
    const std::string e = testing::ErrorOf([&] { ParseFeatureFile(b.data(), b.size(), "x.gdf"); });
    EXPECT_NE(e.find("x.gdf: unknown frame method " + std::to_string(bad)), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

TEST_F(FeatureFileTest, TruncatedVersionTwoFileIsAnError) {
  const std::string path = dir_ + "/a.gdf";
  FeatureSet f = Sample(false);
  for (size_t i = 0; i < f.size(); ++i) SetShape(&f.keypoints[i], 1.5, 0.3 * i);
  WriteFeatureFile(path, f);
  const std::vector<uint8_t> bytes = ReadFileBytes(path);
  const size_t v1_size = 128 + 5 * 24 + 5 * 128 * 4 + 8;  // the size the same file had in version 1
  for (size_t keep : {size_t{4}, size_t{130}, size_t{128 + 36 * 2 + 10}, v1_size, bytes.size() - 12,
                      bytes.size() - 1}) {
    const std::vector<uint8_t> b(bytes.begin(), bytes.begin() + keep);
    const std::string e = testing::ErrorOf([&] { ParseFeatureFile(b.data(), b.size(), "x.gdf"); });
    EXPECT_EQ(e.rfind("x.gdf: ", 0), 0u) << keep << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  const std::vector<uint8_t> cut(bytes.begin(), bytes.end() - 12);
  EXPECT_NE(testing::ErrorOf([&] { ParseFeatureFile(cut.data(), cut.size(), "x.gdf"); })
                .find("truncated or damaged"),
            std::string::npos);
  // Nor does a version 2 file relabelled version 1 (its records are 36 bytes).
  std::vector<uint8_t> relabelled = bytes;
  relabelled[8] = 1;
  Reseal(&relabelled);
  EXPECT_NE(testing::ErrorOf([&] { ParseFeatureFile(relabelled.data(), relabelled.size(), "x.gdf"); })
                .find("x.gdf: file is"),
            std::string::npos);
}

// A shape that is not symmetric positive definite has no ellipse (and no
// COLMAP frame): never written, refused under a valid checksum.
TEST_F(FeatureFileTest, ShapesThatAreNotPositiveDefiniteAreRefused) {
  FeatureSet f = Sample(false);
  f.keypoints[2].shape_xy = 2;  // [[1, 2], [2, 1]]: determinant -3
  EXPECT_NE(testing::ErrorOf([&] { WriteFeatureFile(dir_ + "/bad.gdf", f); }).find("keypoint 2 has an affine shape"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/bad.gdf"));
  const std::string path = dir_ + "/a.gdf";
  WriteFeatureFile(path, Sample(false));
  const std::vector<uint8_t> bytes = ReadFileBytes(path);
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), -1.0f, 0.0f}) {
    std::vector<uint8_t> b = bytes;
    std::memcpy(b.data() + 128 + 36 * 2 + 24, &bad, 4);  // keypoint 2's shape_xx
    Reseal(&b);
    const std::string e = testing::ErrorOf([&] { ParseFeatureFile(b.data(), b.size(), "x.gdf"); });
    EXPECT_NE(e.find("x.gdf: keypoint 2 has an affine shape that is not positive definite"), std::string::npos)
        << e;
  }
}

}  // namespace
}  // namespace geodesc
