// The HPatches patch-set reader / writer and the descriptor CSV files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "evaluation/hpatches_csv.h"
#include "evaluation/hpatches_dataset.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;
using testing::ErrorOf;

HPatchesSequence Tiny(const std::string& name, int n) {
  HPatchesSequence s;
  s.name = name;
  for (int t = 0; t < kHPatchesImageCount; ++t) {
    cv::Mat m(n * kHPatchesPatchSize, kHPatchesPatchSize, CV_8U);
    cv::randu(m, 0, 256);
    s.images.push_back(m);
  }
  return s;
}

TEST(HPatchesDataset, WriteReadRoundTrip) {
  testing::ScopedTempDir dir;
  HPatchesSequence s = Tiny("v_tiny", 3);
  WriteHPatchesSequence(dir / "v_tiny", s);
  for (const std::string& t : HPatchesImageTypes()) EXPECT_TRUE(fs::exists(dir / ("v_tiny/" + t + ".png"))) << t;
  EXPECT_EQ(ListHPatchesSequences(dir.path()), std::vector<std::string>({"v_tiny"}));
  HPatchesSequence r = ReadHPatchesSequence(dir / "v_tiny");
  EXPECT_EQ(r.name, "v_tiny");
  ASSERT_EQ(r.size(), 3u);
  for (int t = 0; t < kHPatchesImageCount; ++t) EXPECT_EQ(cv::norm(r.images[t], s.images[t], cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(r.Patch(HPatchesImageIndex('h', 2), 1), s.images[7].rowRange(65, 130), cv::NORM_INF), 0);
  EXPECT_FALSE(r.illumination());
}

TEST(HPatchesDataset, MalformedSetsAreClearErrors) {
  testing::ScopedTempDir dir;
  WriteHPatchesSequence(dir / "i_bad", Tiny("i_bad", 2));
  fs::remove(dir / "i_bad/ref.png");
  EXPECT_NE(ErrorOf([&] { ReadHPatchesSequence(dir / "i_bad"); }).find("ref.png: missing"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ListHPatchesSequences(dir.path()); }).find("no HPatches sequences"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ListHPatchesSequences(dir / "nope"); }).find("no such directory"), std::string::npos);

  WriteHPatchesSequence(dir / "i_bad", Tiny("i_bad", 2));
  cv::imwrite(dir / "i_bad/e3.png", cv::Mat(130, 64, CV_8U, cv::Scalar(7)));
  EXPECT_NE(ErrorOf([&] { ReadHPatchesSequence(dir / "i_bad"); }).find("e3.png: width 64"), std::string::npos);

  cv::imwrite(dir / "i_bad/e3.png", cv::Mat(195, 65, CV_8U, cv::Scalar(7)));
  EXPECT_NE(ErrorOf([&] { ReadHPatchesSequence(dir / "i_bad"); }).find("e3.png: 3 patches, ref.png has 2"),
            std::string::npos);

  cv::imwrite(dir / "i_bad/e3.png", cv::Mat(100, 65, CV_8U, cv::Scalar(7)));
  EXPECT_NE(ErrorOf([&] { ReadHPatchesSequence(dir / "i_bad"); }).find("not a multiple of 65"), std::string::npos);
}

TEST(HPatchesCsv, RoundTripFloatAndUint8) {
  testing::ScopedTempDir dir;
  cv::Mat f(5, 128, CV_32F), q(5, 128, CV_8U);
  cv::randn(f, 0, 1);
  cv::randu(q, 0, 256);
  WriteDescriptorCsv(dir / "f.csv", f);
  WriteDescriptorCsv(dir / "q.csv", q);
  cv::Mat rf = ReadDescriptorCsv(dir / "f.csv"), rq = ReadDescriptorCsv(dir / "q.csv");
  ASSERT_EQ(rf.rows, 5);
  ASSERT_EQ(rf.cols, 128);
  EXPECT_LT(cv::norm(rf, f, cv::NORM_INF), 1e-6);
  cv::Mat qf;
  q.convertTo(qf, CV_32F);
  EXPECT_EQ(cv::norm(rq, qf, cv::NORM_INF), 0);

  std::vector<cv::Mat> by_type(kHPatchesImageCount, f);
  WriteSequenceDescriptors(dir / "geodesc/v_x", by_type);
  EXPECT_TRUE(fs::exists(dir / "geodesc/v_x/t5.csv"));
  EXPECT_EQ(ReadSequenceDescriptors(dir / "geodesc/v_x", 5).size(), 16u);
  EXPECT_NE(ErrorOf([&] { ReadSequenceDescriptors(dir / "geodesc/v_x", 6); }).find("5 rows, expected 6"),
            std::string::npos);
}

TEST(HPatchesCsv, OfficialLayoutWithSpacesAndBadFiles) {
  testing::ScopedTempDir dir;
  // numpy.savetxt(fmt='%10.5f', delimiter=','), as the official extraction scripts write.
  std::ofstream(dir / "a.csv") << "   0.50000,  -1.25000,   3.00000\n   1.00000,   2.00000,   3.00000\n";
  cv::Mat a = ReadDescriptorCsv(dir / "a.csv");
  ASSERT_EQ(a.rows, 2);
  ASSERT_EQ(a.cols, 3);
  EXPECT_FLOAT_EQ(a.at<float>(0, 1), -1.25f);
  std::ofstream(dir / "ragged.csv") << "1,2,3\n1,2\n";
  EXPECT_NE(ErrorOf([&] { ReadDescriptorCsv(dir / "ragged.csv"); }).find("ragged.csv:2: 2 values"), std::string::npos);
  std::ofstream(dir / "text.csv") << "1,x,3\n";
  EXPECT_NE(ErrorOf([&] { ReadDescriptorCsv(dir / "text.csv"); }).find("not a comma-separated row"), std::string::npos);
  std::ofstream(dir / "empty.csv") << "";
  EXPECT_NE(ErrorOf([&] { ReadDescriptorCsv(dir / "empty.csv"); }).find("empty"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadDescriptorCsv(dir / "missing.csv"); }).find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
