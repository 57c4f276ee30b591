#include "describe/view_synthesis.h"

#include <gtest/gtest.h>

#include "describe/pipelined_extraction.h"
#include "describe/sift_descriptor.h"

#include <opencv2/imgproc.hpp>

#include "support/error_of.h"
#include "support/test_images.h"

namespace geodesc {
namespace {

TEST(ViewSynthesis, DefaultViewsAreAsifts) {
  const std::vector<SyntheticView> v = PlanViews(ViewSynthesisOptions{});
  // t = sqrt 2: 50.9 degree steps (4 views), t = 2: 36 (5), t = 2 sqrt 2: 25.5 (8).
  ASSERT_EQ(v.size(), 17u);
  EXPECT_DOUBLE_EQ(v[0].tilt, std::sqrt(2.0));
  EXPECT_NEAR(v[1].rotation_deg, 72 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(v[4].rotation_deg, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(v[4].tilt, 2.0);
  for (const SyntheticView& x : v) EXPECT_LT(x.rotation_deg, 180.0);
}

TEST(ViewSynthesis, TheViewIsTheImageUnderItsWarp) {
  const cv::Mat img = testing::TexturedImage(220, 160, 11);
  cv::Mat smooth;
  cv::GaussianBlur(img, smooth, cv::Size(0, 0), 2.5);  // so that the view's own blur changes little
  for (SyntheticView v : PlanViews(ViewSynthesisOptions{})) {
    const cv::Mat view = RenderView(smooth, &v);
    double err = 0;
    int n = 0;
    for (int y = 20; y < img.rows - 20; y += 9) {
      for (int x = 20; x < img.cols - 20; x += 9) {
        const cv::Vec3d p(x, y, 1);
        const double qx = v.to_view.row(0).dot(cv::Matx13d(p[0], p[1], p[2])), qy = v.to_view.row(1).dot(cv::Matx13d(p[0], p[1], p[2]));
        cv::Mat s;
        cv::getRectSubPix(view, cv::Size(1, 1), cv::Point2f(static_cast<float>(qx), static_cast<float>(qy)), s, CV_32F);
        err += std::abs(s.at<float>(0) - smooth.at<uint8_t>(y, x));
        ++n;
      }
    }
    EXPECT_LT(err / n, 6.0) << "tilt " << v.tilt << ", rotation " << v.rotation_deg;
  }
}

TEST(ViewSynthesis, KeypointsMapBackThroughTheInverseWarp) {
  SyntheticView v;
  v.tilt = 2;
  v.rotation_deg = 30;
  RenderView(cv::Mat(100, 140, CV_8UC1, cv::Scalar(0)), &v);
  const cv::Matx23d& m = v.to_view;
  Keypoint k;
  k.x = static_cast<float>(m(0, 0) * 70 + m(0, 1) * 40 + m(0, 2));
  k.y = static_cast<float>(m(1, 0) * 70 + m(1, 1) * 40 + m(1, 2));
  k.scale = 3;
  k.orientation = 0;
  Keypoint outside = k;
  outside.x = -500;
  std::vector<int> kept;
  const Keypoints back = MapToOriginal({k, outside}, m, 140, 100, &kept);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(kept, std::vector<int>{0});
  EXPECT_NEAR(back[0].x, 70, 1e-3);
  EXPECT_NEAR(back[0].y, 40, 1e-3);
  // The inverse warp's mean stretch: about sqrt(t) (exactly: 1 / sqrt(det), the canvas width is rounded).
  const double det = std::abs(m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0));
  EXPECT_NEAR(back[0].scale, 3 / std::sqrt(det), 1e-4);
  EXPECT_NEAR(back[0].scale, 3 * std::sqrt(2.0), 0.05);
  // The view's x axis is the original's direction rotated by -30 degrees, stretched by t.
  const cv::Matx22d inv = cv::Matx22d(m(0, 0), m(0, 1), m(1, 0), m(1, 1)).inv();
  EXPECT_NEAR(back[0].orientation, std::fmod(std::atan2(inv(1, 0), inv(0, 0)) + 2 * CV_PI, 2 * CV_PI), 1e-5);
}

// A strong synthetic tilt: SIFT alone finds few correct matches; the views find many more.
TEST(ViewSynthesis, RecoversAStrongTilt) {
  const cv::Mat a = testing::TexturedImage(360, 360, 21);
  // b: a rotated by 40 degrees and compressed by 3.5 along x, about the centre.
  const double t = 3.5, r = 40 * CV_PI / 180;
  const cv::Matx33d to_centre(1, 0, -180, 0, 1, -180, 0, 0, 1), back(1, 0, 180, 0, 1, 180, 0, 0, 1);
  const cv::Matx33d rot(std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r), 0, 0, 0, 1), squeeze(1 / t, 0, 0, 0, 1, 0, 0, 0, 1);
  const cv::Matx33d H = back * squeeze * rot * to_centre;
  cv::Mat b;
  cv::warpPerspective(a, b, cv::Mat(H), a.size(), cv::INTER_AREA, cv::BORDER_CONSTANT, cv::Scalar(128));
  ExtractionOptions ex;
  ex.kind = DescriptorKind::kSift;
  ex.detector.max_keypoints = 1500;
  PairMatchOptions pm;
  pm.matching.ratio = 0.8f;
  pm.verification.model = GeometryModel::kHomography;
  auto correct = [&](const ViewSynthesisResult& res) {
    size_t n = 0;
    for (const Match& m : res.putative) {
      const Keypoint& ka = res.a.keypoints[m.a];
      const Keypoint& kb = res.b.keypoints[m.b];
      const cv::Vec3d p = H * cv::Vec3d(ka.x, ka.y, 1);
      n += std::hypot(p[0] / p[2] - kb.x, p[1] / p[2] - kb.y) <= 3;
    }
    return n;
  };
  ViewSynthesisOptions vs;
  vs.min_inliers = 1;  // the plain match has at least one: no views
  const ViewSynthesisResult plain = MatchWithViewSynthesis(a, b, ex, pm, vs);
  EXPECT_FALSE(plain.synthesised);
  vs.min_inliers = 0;  // always
  vs.max_keypoints_per_view = 800;
  const ViewSynthesisResult views = MatchWithViewSynthesis(a, b, ex, pm, vs);
  ASSERT_TRUE(views.synthesised);
  EXPECT_EQ(views.views_a, 18u);
  EXPECT_EQ(views.plain_inliers, plain.verification.num_inliers);
  const size_t c_plain = correct(plain), c_views = correct(views);
  EXPECT_GT(c_views, 2 * c_plain + 20) << "plain " << c_plain << ", with views " << c_views;
  // Duplicates merged: no two kept matches share both ends within 2 px.
  for (size_t i = 0; i < views.putative.size() && i < 300; ++i)
    for (size_t j = i + 1; j < views.putative.size() && j < 300; ++j) {
      const Keypoint &ai = views.a.keypoints[views.putative[i].a], &aj = views.a.keypoints[views.putative[j].a];
      const Keypoint &bi = views.b.keypoints[views.putative[i].b], &bj = views.b.keypoints[views.putative[j].b];
      EXPECT_FALSE(std::hypot(ai.x - aj.x, ai.y - aj.y) <= 2 && std::hypot(bi.x - bj.x, bi.y - bj.y) <= 2);
    }
}

// `a` rotated by 40 degrees and compressed by 3.5 along x about the centre, into *b; returns the homography.
cv::Matx33d StrongTilt(const cv::Mat& a, cv::Mat* b) {
  const double t = 3.5, r = 40 * CV_PI / 180, c = a.cols / 2.0;
  const cv::Matx33d H = cv::Matx33d(1, 0, c, 0, 1, c, 0, 0, 1) * cv::Matx33d(1 / t, 0, 0, 0, 1, 0, 0, 0, 1) *
                        cv::Matx33d(std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r), 0, 0, 0, 1) *
                        cv::Matx33d(1, 0, -c, 0, 1, -c, 0, 0, 1);
  cv::warpPerspective(a, *b, cv::Mat(H), a.size(), cv::INTER_AREA, cv::BORDER_CONSTANT, cv::Scalar(128));
  return H;
}

ExtractionOptions SiftWithViews(int per_view) {
  ExtractionOptions ex;
  ex.kind = DescriptorKind::kSift;
  ex.detector.max_keypoints = 1500;
  ex.view_synthesis = true;
  ex.views.max_keypoints_per_view = per_view;
  return ex;
}

// Extraction with views: the plain features first, unchanged; then the views'
// keypoints, none a duplicate of a plain one, each described in its own view.
TEST(ViewSynthesis, ExtractionAddsTheViewsFeaturesOnce) {
  const cv::Mat img = testing::TexturedImage(300, 240, 31);
  ExtractionOptions ex = SiftWithViews(300);
  ExtractionOptions plain_options = ex;
  plain_options.view_synthesis = false;
  const FeatureSet plain = FeatureExtractor(plain_options).Extract(img);
  const FeatureSet with = FeatureExtractor(ex).Extract(img);
  const size_t n = plain.size();
  ASSERT_GT(n, 50u);
  ASSERT_GT(with.size(), n + 100) << "the views added too few keypoints";
  ASSERT_EQ(static_cast<size_t>(with.descriptors.rows), with.size());
  for (size_t i = 0; i < n; ++i) {
    EXPECT_EQ(with.keypoints[i].x, plain.keypoints[i].x);
    EXPECT_EQ(with.keypoints[i].y, plain.keypoints[i].y);
  }
  EXPECT_EQ(cv::norm(with.descriptors.rowRange(0, static_cast<int>(n)), plain.descriptors, cv::NORM_INF), 0);
  for (size_t j = n; j < with.size(); ++j) {
    const Keypoint& k = with.keypoints[j];
    ASSERT_TRUE(k.x >= 0 && k.y >= 0 && k.x <= img.cols - 1 && k.y <= img.rows - 1);
    for (size_t i = 0; i < n; ++i) {
      const Keypoint& o = plain.keypoints[i];
      const double ratio = std::max(k.scale, o.scale) / std::min(k.scale, o.scale);
      ASSERT_FALSE(std::hypot(k.x - o.x, k.y - o.y) <= ex.views.duplicate_px && ratio < ex.views.duplicate_scale)
          << "keypoint " << j << " repeats plain keypoint " << i;
    }
  }
  // The added descriptors are SIFT of each keypoint in the view that found it.
  const ViewKeypoints v = SynthesiseViewKeypoints(img, plain.keypoints, ex.detector, ex.views);
  ASSERT_EQ(v.original.size(), with.size() - n);
  ASSERT_FALSE(v.in_view.empty());
  const int view = v.view_image[0];
  size_t count = 0;
  while (count < v.in_view.size() && v.view_image[count] == view) ++count;
  const cv::Mat expected =
      ComputeSiftDescriptors(v.images[static_cast<size_t>(view)], Keypoints(v.in_view.begin(), v.in_view.begin() + count), false);
  EXPECT_LT(cv::norm(with.descriptors.rowRange(static_cast<int>(n), static_cast<int>(n + count)), expected, cv::NORM_INF), 1e-6);
  // And not SIFT at the mapped position in the original (the views would then add nothing).
  const cv::Mat in_original =
      ComputeSiftDescriptors(img, Keypoints(v.original.begin(), v.original.begin() + count), false);
  EXPECT_GT(cv::norm(expected, in_original, cv::NORM_INF), 0.1);
}

// One feature set per image, matched as any other (mutual NN + ratio over the
// union): the de-duplicated views still recover a strong tilt.
TEST(ViewSynthesis, ExtractedViewsMatchAStrongTilt) {
  const cv::Mat a = testing::TexturedImage(360, 360, 21);
  cv::Mat b;
  const cv::Matx33d H = StrongTilt(a, &b);
  ExtractionOptions ex = SiftWithViews(800);
  ExtractionOptions plain_options = ex;
  plain_options.view_synthesis = false;
  PairMatchOptions pm;
  pm.matching.ratio = 0.8f;
  pm.verification.model = GeometryModel::kHomography;
  auto correct = [&](const FeatureSet& fa, const FeatureSet& fb) {
    const PairMatchResult r = MatchFeatureSets(fa, fb, pm);
    size_t c = 0;
    for (const Match& m : r.putative) {
      const Keypoint& ka = fa.keypoints[m.a];
      const Keypoint& kb = fb.keypoints[m.b];
      const cv::Vec3d p = H * cv::Vec3d(ka.x, ka.y, 1);
      c += std::hypot(p[0] / p[2] - kb.x, p[1] / p[2] - kb.y) <= 3;
    }
    return c;
  };
  FeatureExtractor plain(plain_options), views(ex);
  const size_t c_plain = correct(plain.Extract(a), plain.Extract(b));
  const size_t c_views = correct(views.Extract(a), views.Extract(b));
  EXPECT_GT(c_views, 2 * c_plain + 20) << "plain " << c_plain << ", with views " << c_views;
}

// The pipelined path (extract, the Python API's batches) gives what Extract gives.
TEST(ViewSynthesis, PipelinedExtractionWithViewsIsExtract) {
  const cv::Mat img = testing::TexturedImage(200, 180, 7);
  ExtractionOptions ex = SiftWithViews(200);
  ex.kind = DescriptorKind::kRootSift;
  FeatureExtractor extractor(ex);
  const FeatureSet once = extractor.Extract(img);
  FeatureSet piped;
  ExtractPipelined(extractor, 1, [&](size_t) { return img; }, [&](size_t, FeatureSet&& f) { piped = std::move(f); });
  ASSERT_EQ(piped.size(), once.size());
  EXPECT_EQ(cv::norm(piped.descriptors, once.descriptors, cv::NORM_INF), 0);
}

TEST(ViewSynthesis, BadOptionsAreClearErrors) {
  ViewSynthesisOptions o;
  o.tilts = {1.0};
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("tilts must be in (1, 8]"), std::string::npos);
  o = {};
  o.rotation_step_deg = 1;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("rotation step"), std::string::npos);
  ExtractionOptions ex = SiftWithViews(4);  // checked with the extraction options, before any work
  EXPECT_NE(testing::ErrorOf([&] { FeatureExtractor f(ex); }).find("at least 16 keypoints per view"), std::string::npos);
  ex = SiftWithViews(100);
  ex.views.duplicate_scale = 0.5;
  EXPECT_NE(testing::ErrorOf([&] { ex.Check(); }).find("duplicate_scale"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
