// Training pairs from warps: correspondences given by the homography, and the
// dataset the trainer reads.
#include "dataset/warp_pairs.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <iostream>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "matching/homography_io.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "support/test_images.h"
#include "support/wide_crops.h"

namespace geodesc {
namespace {

// Rotation by `degrees` and scaling by `s` about (cx, cy).
cv::Mat Similarity(double degrees, double s, double cx, double cy) {
  cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(static_cast<float>(cx), static_cast<float>(cy)), degrees, s), H;
  H = cv::Mat::eye(3, 3, CV_64F);
  m.copyTo(H.rowRange(0, 2));
  return H;
}

Keypoint At(float x, float y, float scale, float orientation) {
  Keypoint k;
  k.x = x;
  k.y = y;
  k.scale = scale;
  k.orientation = orientation;
  return k;
}

// b = a carried by H: position by H, scale by the local scale, orientation by the local rotation.
Keypoint Carried(const Keypoint& a, const cv::Mat& H) {
  const cv::Point2d p = ApplyHomography(H, a.x, a.y);
  const cv::Matx22d J = HomographyJacobian(H, a.x, a.y);
  const cv::Vec2d d = J * cv::Vec2d(std::cos(a.orientation), std::sin(a.orientation));
  return At(static_cast<float>(p.x), static_cast<float>(p.y),
            static_cast<float>(a.scale * std::sqrt(cv::determinant(cv::Matx22d(J)))),
            static_cast<float>(std::atan2(d[1], d[0])));
}

TEST(HomographyJacobian, MatchesFiniteDifferences) {
  cv::Mat H = (cv::Mat_<double>(3, 3) << 1.1, 0.2, 5, -0.1, 0.9, 3, 2e-4, -1e-4, 1);
  auto map = [&](double x, double y) {
    const cv::Point2d p = ApplyHomography(H, x, y);
    return cv::Vec2d(p.x, p.y);
  };
  const double x = 120, y = 80, e = 1e-4;
  const cv::Matx22d J = HomographyJacobian(H, x, y);
  const cv::Vec2d dx = (map(x + e, y) - map(x - e, y)) / (2 * e), dy = (map(x, y + e) - map(x, y - e)) / (2 * e);
  EXPECT_NEAR(J(0, 0), dx[0], 1e-6);
  EXPECT_NEAR(J(1, 0), dx[1], 1e-6);
  EXPECT_NEAR(J(0, 1), dy[0], 1e-6);
  EXPECT_NEAR(J(1, 1), dy[1], 1e-6);
}

TEST(WarpCorrespondences, FindsTheCarriedKeypointsAndRejectsWrongScaleOrOrientation) {
  const cv::Size size(400, 300);
  const cv::Mat H = Similarity(30, 1.3, 200, 150);
  Keypoints a, b;
  for (int i = 0; i < 5; ++i) a.push_back(At(150.f + 20 * i, 120.f + 10 * i, 1.5f, 0.3f * i));
  for (const Keypoint& k : a) b.push_back(Carried(k, H));
  b[1].scale *= 1.6f;         // scale off by 2^0.68
  b[2].orientation += 0.6f;   // 34 degrees off
  b[3].x += 2.5f;             // too far
  b.push_back(At(b[4].x + 0.8f, b[4].y, b[4].scale, b[4].orientation));  // a second, farther candidate of a[4]
  WarpCorrespondenceOptions o;
  o.window_k = 12;
  const std::vector<WarpCorrespondence> c = WarpCorrespondences(a, size, b, size, H, o);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].a, 0u);
  EXPECT_EQ(c[0].b, 0u);
  EXPECT_EQ(c[1].a, 4u);
  EXPECT_EQ(c[1].b, 4u);  // the nearer of the two
  EXPECT_NEAR(c[0].s_patch, 1.0, 1e-6);  // a similarity has no tilt
}

TEST(WarpCorrespondences, OneToOneAndInsideBothImages) {
  const cv::Size size(400, 300);
  const cv::Mat H = Similarity(0, 1.0, 200, 150);
  // Two photo keypoints near one warp keypoint: only the nearer keeps it.
  Keypoints a = {At(200, 150, 2, 0), At(200.9f, 150, 2, 0), At(10, 150, 2, 0)};
  Keypoints b = {At(200.2f, 150, 2, 0), At(10, 150, 2, 0)};
  WarpCorrespondenceOptions o;
  o.window_k = 12;
  std::vector<WarpCorrespondence> c = WarpCorrespondences(a, size, b, size, H, o);
  ASSERT_EQ(c.size(), 1u) << "the keypoint at x = 10 has a patch (12 sigma = 24 px) leaving the image";
  EXPECT_EQ(c[0].a, 0u);
  EXPECT_EQ(c[0].b, 0u);
  // A tilted view: s_patch falls with the tilt.
  cv::Mat T = (cv::Mat_<double>(3, 3) << 0.6, 0, 80, 0, 1, 0, 0, 0, 1);  // x squeezed: cos tilt = 0.6
  Keypoints at = {At(200, 150, 2, 0)};
  Keypoints bt = {Carried(at[0], T)};
  o.max_scale_log2 = 0.5;
  c = WarpCorrespondences(at, size, bt, size, T, o);
  ASSERT_EQ(c.size(), 1u);
  const double tilt = std::acos(0.6) * 180 / M_PI;  // 53 degrees
  EXPECT_NEAR(c[0].s_patch, std::exp(-tilt * tilt / (2 * 15.0 * 15.0)), 1e-5);
}

// The patch is cut turned by its orientation: at 45 degrees its corners reach
// sqrt 2 further than the axis-aligned square's.
TEST(WarpCorrespondences, TheTurnedPatchMustFitTheImage) {
  const cv::Size size(400, 300);
  const cv::Mat H = Similarity(0, 1.0, 200, 150);
  WarpCorrespondenceOptions o;
  o.window_k = 12;  // sigma 2: half side 12 x 2^0.25 = 14.3 px, turned 45 degrees 20.2 px
  const Keypoints upright = {At(17, 150, 2, 0)};
  const Keypoints turned = {At(17, 150, 2, static_cast<float>(M_PI / 4))};
  EXPECT_EQ(WarpCorrespondences(upright, size, upright, size, H, o).size(), 1u);
  EXPECT_EQ(WarpCorrespondences(turned, size, turned, size, H, o).size(), 0u);
  const Keypoints turned_inside = {At(22, 150, 2, static_cast<float>(M_PI / 4))};
  EXPECT_EQ(WarpCorrespondences(turned_inside, size, turned_inside, size, H, o).size(), 1u);
}

TEST(WarpCorrespondences, RejectsBadInput) {
  WarpCorrespondenceOptions o;
  o.max_distance_px = 0;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("distance"), std::string::npos);
  WarpPairsOptions p;
  EXPECT_NE(testing::ErrorOf([&] { p.Check(); }).find("no images"), std::string::npos);
  p.images = {"x.png"};
  p.warps_per_image = 0;
  EXPECT_NE(testing::ErrorOf([&] { p.Check(); }).find("warps per image"), std::string::npos);
  p.warps_per_image = 2;
  p.max_pair_matches = 10;
  EXPECT_NE(testing::ErrorOf([&] { p.Check(); }).find("the cap"), std::string::npos);
}

// Two generated photos -> a dataset whose corresponding patches look alike
// (far more than patches of different points), written and read back.
TEST(WarpPairs, CorrespondingPatchesMatchAndTheDatasetReadsBack) {
  testing::ScopedTempDir dir;
  WarpPairsOptions o;
  for (int i = 0; i < 2; ++i) {
    o.images.push_back(dir.path() + "/photo" + std::to_string(i) + ".png");
    cv::imwrite(o.images.back(), testing::TexturedImage(480, 360, 11 + i));
  }
  o.warp.noise_sigma = 0;
  o.min_pair_matches = 16;
  o.max_pair_matches = 40;
  const WarpPairs w = MakeWarpPairs(o);
  const SceneDataset& d = w.dataset;
  ASSERT_GE(d.pairs.size(), 2u);
  for (const ImagePairSet& pair : d.pairs) EXPECT_LE(pair.correspondences.size(), o.max_pair_matches);
  ASSERT_EQ(w.pixels.size(), d.records.size() * 1024);
  EXPECT_EQ(w.summary["pairs"], d.pairs.size());
  double same = 0, other = 0;
  size_t n = 0;
  auto ncc = [&](uint32_t i, uint32_t j) {
    cv::Mat p(32, 32, CV_8U, const_cast<uint8_t*>(&w.pixels[size_t{i} * 1024])),
        q(32, 32, CV_8U, const_cast<uint8_t*>(&w.pixels[size_t{j} * 1024])), r;
    cv::matchTemplate(p, q, r, cv::TM_CCOEFF_NORMED);
    return static_cast<double>(r.at<float>(0, 0));
  };
  for (const ImagePairSet& pair : d.pairs) {
    EXPECT_NE(d.images[pair.image_b].find("#warp"), std::string::npos);
    for (size_t k = 0; k < pair.correspondences.size(); ++k) {
      const Correspondence& c = pair.correspondences[k];
      EXPECT_EQ(d.records[c.patch_a].image, pair.image_a);
      EXPECT_EQ(d.records[c.patch_b].image, pair.image_b);
      EXPECT_EQ(d.records[c.patch_a].point, d.records[c.patch_b].point);
      const Correspondence& next = pair.correspondences[(k + 1) % pair.correspondences.size()];
      same += ncc(c.patch_a, c.patch_b);
      other += ncc(c.patch_a, next.patch_b);
      ++n;
    }
  }
  EXPECT_GT(same / n, 0.6) << "corresponding patches should show the same texture";
  EXPECT_LT(other / n, 0.3);
  WriteWarpPairs(w, dir.path() + "/dataset");
  const SceneDataset back = ReadSceneDataset(dir.path() + "/dataset");
  EXPECT_EQ(back.records.size(), d.records.size());
  EXPECT_EQ(back.pairs.size(), d.pairs.size());
  EXPECT_EQ(back.num_points(), d.num_points());
  EXPECT_NEAR(back.window_k, o.correspondence.window_k, 1e-9);
  EXPECT_TRUE(std::filesystem::exists(dir.path() + "/dataset/match_sets.png"));
  EXPECT_EQ(back.summary["correspondences"], w.summary["correspondences"]);

  // Version 2: the photo is the plane, so the relative transform of a pair is
  // H's Jacobian at the photo keypoint; the wide crops hold the patches.
  EXPECT_EQ(back.version, 2u);
  RequirePatchGeometry(back);
  std::shared_ptr<PatchArray> crops = OpenWideCrops(back);
  ASSERT_EQ(crops->size(), d.records.size());
  std::vector<const uint8_t*> patches, wide;
  for (const ImagePairSet& pair : back.pairs)
    for (const Correspondence& c : pair.correspondences) {
      const PatchRecord& a = back.records[c.patch_a];
      const Eigen::Matrix2d relative = RelativeImageAffine(back, c.patch_a, c.patch_b);
      Eigen::Matrix2d frame_a;
      frame_a << back.geometry[c.patch_a].frame[0], back.geometry[c.patch_a].frame[1],
          back.geometry[c.patch_a].frame[2], back.geometry[c.patch_a].frame[3];
      EXPECT_NEAR(frame_a.determinant(), a.scale * a.scale, 1e-3 * a.scale * a.scale);
      EXPECT_NEAR(std::remainder(std::atan2(frame_a(1, 0), frame_a(0, 0)) - a.orientation, 2 * M_PI), 0, 1e-5);
      // Carrying a's orientation by the relative transform gives b's, within the matching tolerance.
      const Eigen::Vector2d carried = relative * Eigen::Vector2d(std::cos(a.orientation), std::sin(a.orientation));
      const double turn = std::remainder(std::atan2(carried.y(), carried.x()) - back.records[c.patch_b].orientation,
                                         2 * M_PI);
      EXPECT_LE(std::abs(turn), o.correspondence.max_orientation_deg * M_PI / 180 + 1e-4);
      for (uint32_t i : {c.patch_a, c.patch_b}) {
        patches.push_back(back.patches->patch(i));
        wide.push_back(crops->patch(i));
      }
    }
  const double blur_px =
      testing::CropToPatchBlurPx(back.level_blur, back.crop_blur, back.window_k, back.crop_span, back.crop_size);
  const testing::CropAgreement agree =
      testing::MeasureCropAgreement(patches, wide, o.crop_size, o.crop_span, 3, 1.1, blur_px);
  // Measured: 0.54 grey levels centred (two bilinear resamplings, uint8
  // rounding, the crop blurred to the patch's level), 2.9 shifted by 3 crop
  // pixels (1.4 patch pixels), 2.7 at a span 10% off.
  EXPECT_LT(agree.centred, 1.0) << "grey levels";
  EXPECT_GT(agree.shifted, 4 * agree.centred);
  EXPECT_GT(agree.rescaled, 4 * agree.centred);
  std::cout << "wide crops against patches, mean |difference|: centred " << agree.centred << ", shifted "
            << agree.shifted << ", rescaled " << agree.rescaled << "\n";
}

}  // namespace
}  // namespace geodesc
