#include "features/patch_sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "image/scale_space.h"
#include "support/cpu_skip.h"
#include "support/test_images.h"
#include "util/error.h"

namespace geodesc {
namespace {

// A linear ramp survives Gaussian blur, decimation and bilinear interpolation
// exactly (away from the borders), so every sample of a patch can be checked
// against the closed form of Eq. (1).
TEST(PatchSampler, GeometryMatchesEquationOneExactly) {
  const int w = 640, h = 480;
  const double a = 0.21, b = -0.13, c = 100.0;
  cv::Mat ramp(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) ramp.at<float>(y, x) = static_cast<float>(a * x + b * y + c);
  const double k = 12.0;
  Keypoints kps = {{320.0f, 240.0f, 1.3f, 0.4f, 0, 0},    // full-resolution level
                   {300.5f, 250.25f, 4.1f, -2.0f, 0, 0},  // step 2
                   {330.0f, 230.0f, 9.0f, 2.9f, 0, 0}};   // step 4
  ScaleSpace ss(ramp, MaxScale(kps));
  PatchSamplerOptions options;
  options.window_k = k;
  std::vector<float> out(kps.size() * 1024);
  SamplePatches(ss, kps, options, out.data());
  for (size_t i = 0; i < kps.size(); ++i) {
    const Keypoint& kp = kps[i];
    const double half = k * kp.scale / 2, ct = std::cos(kp.orientation), st = std::sin(kp.orientation);
    double max_err = 0;
    for (int r = 0; r < 32; ++r) {
      for (int col = 0; col < 32; ++col) {
        double u = -1.0 + col / 16.0, v = -1.0 + r / 16.0;
        double x = kp.x + half * (ct * u - st * v), y = kp.y + half * (st * u + ct * v);
        max_err = std::max(max_err, std::abs(out[i * 1024 + r * 32 + col] - (a * x + b * y + c)));
      }
    }
    EXPECT_LT(max_err, 2e-3) << "keypoint " << i;
    // The keypoint itself is output pixel (16, 16).
    EXPECT_NEAR(out[i * 1024 + 16 * 32 + 16], a * kp.x + b * kp.y + c, 1e-3);
  }
}

// A rotated and scaled copy of an image gives (nearly) the same patch for the
// corresponding keypoint.
TEST(PatchSampler, InvariantToSimilarityTransforms) {
  cv::Mat img = testing::TexturedImage(640, 480, 7);
  struct Case { double angle_deg, scale; };
  for (Case cs : {Case{30, 1.0}, Case{-75, 1.0}, Case{0, 1.6}, Case{140, 0.7}}) {
    cv::Mat M = cv::getRotationMatrix2D(cv::Point2f(320, 240), cs.angle_deg, cs.scale);
    cv::Mat warped;
    cv::warpAffine(img, warped, M, img.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    // In image axes (y down) the warp rotates by phi = atan2(M10, M00).
    const double phi = std::atan2(M.at<double>(1, 0), M.at<double>(0, 0));
    Keypoints src = {{320, 240, 3.0f, 0.3f, 0, 0}, {300, 260, 4.5f, -1.0f, 0, 0}, {340, 225, 6.0f, 2.0f, 0, 0}};
    Keypoints dst;
    for (const Keypoint& kp : src) {
      Keypoint q = kp;
      q.x = static_cast<float>(M.at<double>(0, 0) * kp.x + M.at<double>(0, 1) * kp.y + M.at<double>(0, 2));
      q.y = static_cast<float>(M.at<double>(1, 0) * kp.x + M.at<double>(1, 1) * kp.y + M.at<double>(1, 2));
      q.scale = static_cast<float>(kp.scale * cs.scale);
      q.orientation = static_cast<float>(kp.orientation + phi);
      dst.push_back(q);
    }
    PatchSamplerOptions options;
    std::vector<float> pa(src.size() * 1024), pb(src.size() * 1024);
    SamplePatches(ScaleSpace(img, MaxScale(src)), src, options, pa.data());
    SamplePatches(ScaleSpace(warped, MaxScale(dst)), dst, options, pb.data());
    StandardizePatches(pa.data(), src.size(), 32);
    StandardizePatches(pb.data(), dst.size(), 32);
    for (size_t i = 0; i < src.size(); ++i) {
      double corr = 0;
      for (int j = 0; j < 1024; ++j) corr += pa[i * 1024 + j] * pb[i * 1024 + j];
      corr /= 1024;  // both standardised: this is the correlation coefficient
      EXPECT_GT(corr, 0.95) << "angle " << cs.angle_deg << " scale " << cs.scale << " keypoint " << i;
    }
  }
}

TEST(PatchSampler, StandardizeGivesZeroMeanUnitStd) {
  std::vector<float> p(2 * 1024);
  for (size_t i = 0; i < p.size(); ++i) p[i] = static_cast<float>((i * 37) % 251);
  StandardizePatches(p.data(), 2, 32);
  for (int k = 0; k < 2; ++k) {
    double mean = 0, var = 0;
    for (int j = 0; j < 1024; ++j) mean += p[k * 1024 + j];
    mean /= 1024;
    for (int j = 0; j < 1024; ++j) var += (p[k * 1024 + j] - mean) * (p[k * 1024 + j] - mean);
    EXPECT_NEAR(mean, 0, 1e-5);
    EXPECT_NEAR(std::sqrt(var / 1024), 1, 1e-4);
  }
}

// The 16-lane float sums against a double reference, on an area that is not a
// multiple of 16 (the tail loop) and a low-contrast patch on a high mean (where
// float rounding in the sums would show first).
TEST(PatchSampler, StandardizeMatchesDoubleReference) {
  for (size_t area : {size_t{1024}, size_t{1000}, size_t{7}}) {
    std::vector<float> p(area);
    for (size_t i = 0; i < area; ++i) p[i] = 250.0f + 0.01f * static_cast<float>((i * 13) % 17);
    double mean = 0, var = 0;
    for (float v : p) mean += v;
    mean /= area;
    for (float v : p) var += (v - mean) * (v - mean);
    const double inv = 1.0 / (std::sqrt(var / area) + 1e-8);
    std::vector<float> expected(area);
    for (size_t i = 0; i < area; ++i) expected[i] = static_cast<float>((p[i] - mean) * inv);
    StandardizePatch(p.data(), area);
    for (size_t i = 0; i < area; ++i) ASSERT_NEAR(p[i], expected[i], 2e-3) << "area " << area << " pixel " << i;
  }
}

TEST(PatchSampler, ConstantPatchStaysFinite) {
  std::vector<float> p(1024, 77.0f);
  StandardizePatches(p.data(), 1, 32);
  for (float v : p) EXPECT_EQ(v, 0.0f);
}

TEST(PatchSampler, WindowIsKSigmaWide) {
  // Opposite patch corners are k sigma * 31/32 apart along each axis (grid [-1, 15/16]).
  cv::Mat ramp(200, 200, CV_32F);
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) ramp.at<float>(y, x) = static_cast<float>(x);
  Keypoints kps = {{100, 100, 2.0f, 0, 0, 0}};
  PatchSamplerOptions options;
  options.window_k = kReferenceWindowK;
  std::vector<float> out(1024);
  SamplePatches(ScaleSpace(ramp, 2.0), kps, options, out.data());
  EXPECT_NEAR(out[31] - out[0], kReferenceWindowK * 2.0 * 31.0 / 32.0, 1e-3);
}

TEST(ScaleSpace, LevelsFollowSiftLayout) {
  cv::Mat img = testing::TexturedImage(256, 192, 3);
  ScaleSpace ss(img, 20.0);
  ASSERT_GT(ss.num_levels(), 10);
  EXPECT_NEAR(ss.level(0).sigma, 0.8, 1e-12);
  EXPECT_EQ(ss.level(0).step, 1);
  for (int l = 0; l < ss.num_levels(); ++l) {
    const ScaleLevel& level = ss.level(l);
    EXPECT_NEAR(level.sigma, 0.8 * std::pow(2.0, l / 3.0), 1e-9);
    int octave = static_cast<int>(std::floor(std::log2(level.sigma / 1.6) + 1e-9));
    EXPECT_EQ(level.step, octave <= 0 ? 1 : 1 << octave);
    EXPECT_EQ(level.image.cols, (256 + level.step - 1) / level.step);
  }
  EXPECT_EQ(ss.NearestLevel(0.1), 0);
  EXPECT_EQ(ss.NearestLevel(1.6), 3);
  EXPECT_EQ(ss.NearestLevel(1e6), ss.num_levels() - 1);
}

// The gathered (AVX-512) path and the scalar loop sample the same points:
// patches inside and across the image border, every level, both standardised.
TEST(PatchSampler, SimdEqualsScalar) {
  GEODESC_SKIP_WITHOUT_AVX512();
  cv::Mat img = testing::TexturedImage(300, 220, 17);
  Keypoints kps;
  for (int i = 0; i < 60; ++i) {
    kps.push_back({static_cast<float>(5 + (i * 37) % 290), static_cast<float>(3 + (i * 53) % 214),
                   0.9f + 0.35f * (i % 17), -3.0f + 0.1f * i, 0, 0});
  }
  ScaleSpace ss(img, MaxScale(kps));
  for (bool standardize : {false, true}) {
    PatchSamplerOptions o;
    o.standardize = standardize;
    std::vector<float> simd(kps.size() * 1024), scalar(kps.size() * 1024);
    o.simd = true;
    SamplePatches(ss, kps, o, simd.data());
    o.simd = false;
    SamplePatches(ss, kps, o, scalar.data());
    double max_diff = 0;
    for (size_t j = 0; j < simd.size(); ++j) max_diff = std::max(max_diff, double(std::abs(simd[j] - scalar[j])));
    EXPECT_LT(max_diff, standardize ? 1e-3 : 1e-2) << "standardize " << standardize;  // 0..255 raw values
  }
}

// Without AVX-512 (or with it hidden) the fast path is the scalar loop, bit for bit.
TEST(PatchSampler, CpuFallbackSamplesWithoutAvx512) {
  if (HasAvx512Kernels(HostCpu())) GTEST_SKIP() << "AVX-512F present: the fallback is tested with GEODESC_CPU_DISABLE";
  cv::Mat img = testing::TexturedImage(200, 160, 5);
  Keypoints kps;
  for (int i = 0; i < 20; ++i) kps.push_back({20.0f + 7 * i, 30.0f + 5 * i, 1.2f + 0.2f * i, 0.3f * i, 0, 0});
  ScaleSpace ss(img, MaxScale(kps));
  PatchSamplerOptions o;
  std::vector<float> fast(kps.size() * 1024), scalar(kps.size() * 1024);
  SamplePatches(ss, kps, o, fast.data());
  o.simd = false;
  SamplePatches(ss, kps, o, scalar.data());
  EXPECT_EQ(fast, scalar);
}

// level_blur picks the level by blur = level_blur * sigma: 1 is the default
// (the same patches), a smaller one a finer level and sharper patches (the
// reference's half_sigma; TFeat's patches).
TEST(PatchSampler, LevelBlurPicksAFinerLevel) {
  cv::Mat img = testing::TexturedImage(400, 300, 21);
  Keypoints kps;
  for (int i = 0; i < 24; ++i) kps.push_back({100.0f + 9 * i, 80.0f + 5 * i, 3.0f + 0.25f * i, 0.2f * i, 0, 0});
  auto sample = [&](double blur) {
    PatchSamplerOptions o;
    o.window_k = kReferenceWindowK;
    o.level_blur = blur;
    o.simd = false;
    ScaleSpace ss(img, SampledBlur(MinScale(kps), o), SampledBlur(MaxScale(kps), o));
    std::vector<float> out(kps.size() * 1024);
    SamplePatches(ss, kps, o, out.data());
    return out;
  };
  auto sharpness = [](const std::vector<float>& p) {  // mean squared Laplacian
    double s = 0;
    size_t n = 0;
    for (size_t k = 0; k < p.size() / 1024; ++k)
      for (int r = 1; r < 31; ++r)
        for (int c = 1; c < 31; ++c, ++n) {
          const float* q = p.data() + k * 1024 + r * 32 + c;
          const double l = q[-1] + q[1] + q[-32] + q[32] - 4.0 * q[0];
          s += l * l;
        }
    return s / n;
  };
  PatchSamplerOptions o;
  o.window_k = kReferenceWindowK;
  o.simd = false;
  std::vector<float> plain(kps.size() * 1024);
  SamplePatches(ScaleSpace(img, MaxScale(kps)), kps, o, plain.data());
  EXPECT_EQ(sample(1.0), plain);
  EXPECT_GT(sharpness(sample(0.5)), 2.0 * sharpness(plain));
  PatchSamplerOptions bad;
  bad.level_blur = 0;
  EXPECT_THROW(bad.Check(), Error);
}

// SetKeypointFrame inverts scale * KeypointFrame for similarity and affine frames.
TEST(KeypointFrame, SetKeypointFrameRoundTrips) {
  const PatchFrame frames[] = {{2, 0, 0, 2}, {0, -3, 3, 0}, {1.5f, 0.2f, -0.7f, 2.5f}, {4, 1, 0, 0.5f}};
  for (const PatchFrame& a : frames) {
    Keypoint kp;
    kp.x = 7;
    SetKeypointFrame(a, &kp);
    const PatchFrame f = KeypointFrame(kp);
    EXPECT_NEAR(kp.scale * f.a, a.a, 1e-5);
    EXPECT_NEAR(kp.scale * f.b, a.b, 1e-5);
    EXPECT_NEAR(kp.scale * f.c, a.c, 1e-5);
    EXPECT_NEAR(kp.scale * f.d, a.d, 1e-5);
    EXPECT_NEAR(kp.shape_xx * kp.shape_yy - kp.shape_xy * kp.shape_xy, 1, 1e-5);
    EXPECT_EQ(kp.x, 7);
  }
  Keypoint similarity;
  SetKeypointFrame({0, -3, 3, 0}, &similarity);
  EXPECT_FALSE(similarity.HasAffineShape());
  EXPECT_NEAR(similarity.orientation, M_PI / 2, 1e-6);
  Keypoint bad;
  EXPECT_THROW(SetKeypointFrame({1, 0, 0, -1}, &bad), Error);
}

}  // namespace
}  // namespace geodesc
