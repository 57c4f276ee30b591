// hpatches-make on a synthetic sequence: a textured image and five known
// homographies; patch k of ref and of each target must show the same content.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evaluation/hpatches_dataset.h"
#include "evaluation/hpatches_maker.h"
#include "evaluation/patch_orientation.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "support/test_images.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

// Mild viewpoint-like changes about the image centre.
cv::Mat Homography(int k, int w, int h) {
  cv::Mat A = cv::getRotationMatrix2D(cv::Point2f(w / 2.0f, h / 2.0f), 4.0 * k, 1.0 - 0.04 * k);
  cv::Mat H = cv::Mat::eye(3, 3, CV_64F);
  A.copyTo(H.rowRange(0, 2));
  H.at<double>(2, 0) = 1e-5 * k;
  return H;
}

// A textured reference and its five warps, in memory.
void SyntheticSequence(uint64_t seed, std::vector<cv::Mat>* images, std::vector<cv::Mat>* hs) {
  cv::Mat ref = testing::TexturedImage(360, 280, seed);
  images->push_back(ref);
  for (int k = 1; k <= 5; ++k) {
    cv::Mat H = Homography(k, ref.cols, ref.rows), out;
    cv::warpPerspective(ref, out, H, ref.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    images->push_back(out);
    hs->push_back(H);
  }
}

void WriteSequence(const std::string& dir, uint64_t seed) {
  fs::create_directories(dir);
  std::vector<cv::Mat> images, hs;
  SyntheticSequence(seed, &images, &hs);
  for (int k = 0; k < 6; ++k) cv::imwrite(dir + "/img" + std::to_string(k + 1) + ".png", images[static_cast<size_t>(k)]);
  for (int k = 1; k <= 5; ++k) {
    cv::FileStorage fs(dir + "/H1to" + std::to_string(k + 1) + "p.xml", cv::FileStorage::WRITE);
    fs << "H1N" << hs[static_cast<size_t>(k - 1)];
  }
}

double Ncc(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat r;
  cv::matchTemplate(a, b, r, cv::TM_CCOEFF_NORMED);
  return r.at<float>(0, 0);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(HPatchesMaker, PatchesOfOnePointShowTheSameContent) {
  std::vector<cv::Mat> images, hs;
  SyntheticSequence(5, &images, &hs);
  HPatchesMakerOptions o;
  o.max_patches = 80;
  HPatchesMakerStats st;
  HPatchesSequence s = MakeHPatchesSequence("v_synth", images, hs, o, &st);
  ASSERT_GE(s.size(), 40u);
  EXPECT_EQ(st.patches, s.size());
  EXPECT_GT(st.kept[0] + st.kept[1] + st.kept[2], 0u);
  ASSERT_EQ(s.images.size(), 16u);
  for (const cv::Mat& m : s.images) EXPECT_EQ(m.size(), cv::Size(65, 65 * static_cast<int>(s.size())));
  std::vector<double> same_e, same_t, other;
  for (size_t k = 0; k < s.size(); ++k) {
    same_e.push_back(Ncc(s.Patch(0, k), s.Patch(HPatchesImageIndex('e', 1 + k % 5), k)));
    same_t.push_back(Ncc(s.Patch(0, k), s.Patch(HPatchesImageIndex('t', 1 + k % 5), k)));
    other.push_back(Ncc(s.Patch(0, k), s.Patch(HPatchesImageIndex('e', 1), (k + 7) % s.size())));
  }
  EXPECT_GT(Median(same_e), 0.7);
  EXPECT_LT(Median(other), 0.3);
  // More jitter, less alike.
  EXPECT_GT(Median(same_e), Median(same_t));
  EXPECT_GT(st.median_overlap[0], st.median_overlap[1]);
  EXPECT_GT(st.median_overlap[1], st.median_overlap[2]);
}

// --oriented: reference patches come out in their canonical orientation (their
// own dominant gradient along +x), and a point's patches still agree.
TEST(HPatchesMaker, OrientedPatchesAreCanonical) {
  std::vector<cv::Mat> images, hs;
  SyntheticSequence(5, &images, &hs);
  HPatchesMakerOptions o;
  o.max_patches = 60;
  std::vector<double> upright_angle, oriented_angle, same_e;
  for (bool oriented : {false, true}) {
    o.oriented = oriented;
    HPatchesSequence s = MakeHPatchesSequence("v_synth", images, hs, o);
    ASSERT_GE(s.size(), 30u);
    for (size_t k = 0; k < s.size(); ++k) {
      double a = std::abs(DominantGradientOrientation(s.Patch(0, k), 32.0 / o.region_factor));
      (oriented ? oriented_angle : upright_angle).push_back(a);
      if (oriented) same_e.push_back(Ncc(s.Patch(0, k), s.Patch(HPatchesImageIndex('e', 1 + k % 5), k)));
    }
  }
  EXPECT_LT(Median(oriented_angle), 5 * M_PI / 180);
  EXPECT_GT(Median(upright_angle), 20 * M_PI / 180);
  EXPECT_GT(Median(same_e), 0.7);
}

TEST(HPatchesMaker, FolderLayoutAndErrors) {
  testing::ScopedTempDir dir;
  WriteSequence(dir / "seqs/leuven", 6);
  WriteSequence(dir / "seqs/wall", 7);
  HPatchesMakerOptions o;
  o.max_patches = 20;
  std::vector<HPatchesMakerStats> st = MakeHPatchesFromSequences(dir / "seqs", dir / "out", o);
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(ListHPatchesSequences(dir / "out"), std::vector<std::string>({"i_leuven", "v_wall"}));
  EXPECT_TRUE(fs::exists(dir / "out/hpatches-make.json"));
  HPatchesSequence s = ReadHPatchesSequence(dir / "out/v_wall");
  EXPECT_EQ(s.size(), st[1].patches);
  EXPECT_TRUE(ReadHPatchesSequence(dir / "out/i_leuven").illumination());
  EXPECT_EQ(HPatchesSetOriented(dir / "out"), std::optional<bool>(false));
  EXPECT_EQ(HPatchesSetOriented(dir / "seqs"), std::nullopt);  // no manifest: unknown
  o.oriented = true;
  MakeHPatchesFromSequences(dir / "seqs", dir / "out-oriented", o);
  EXPECT_EQ(HPatchesSetOriented(dir / "out-oriented"), std::optional<bool>(true));

  EXPECT_NE(testing::ErrorOf([&] { MakeHPatchesFromSequences(dir / "none", dir / "o2", o); }).find("no such directory"),
            std::string::npos);
  fs::remove(dir / "seqs/wall/H1to4p.xml");
  EXPECT_NE(testing::ErrorOf([&] { MakeHPatchesFromSequences(dir / "seqs", dir / "o3", o); })
                .find("missing homography H1to4p"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "o3"));  // checked before anything is written
}

}  // namespace
}  // namespace geodesc
