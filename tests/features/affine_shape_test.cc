#include "features/affine_shape.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "features/patch_sampler.h"
#include "image/scale_space.h"
#include "support/test_images.h"
#include "util/error.h"

namespace geodesc {
namespace {

constexpr double kPi = 3.14159265358979323846;

Keypoint Shaped(float x, float y, float scale, float orientation, double axis_ratio, double major_angle) {
  // S = R(a) diag(sqrt(r), 1 / sqrt(r)) R(a)^T: determinant 1, axes in ratio r.
  Keypoint kp{x, y, scale, orientation, 0, 0};
  const double l1 = std::sqrt(axis_ratio), l2 = 1 / l1, c = std::cos(major_angle), s = std::sin(major_angle);
  kp.shape_xx = static_cast<float>(l1 * c * c + l2 * s * s);
  kp.shape_xy = static_cast<float>((l1 - l2) * c * s);
  kp.shape_yy = static_cast<float>(l1 * s * s + l2 * c * c);
  return kp;
}

// The major axis angle of a keypoint's ellipse, radians in (-pi/2, pi/2].
double MajorAngle(const Keypoint& kp) {
  return 0.5 * std::atan2(2.0 * kp.shape_xy, static_cast<double>(kp.shape_xx) - kp.shape_yy);
}

double AngleDifference(double a, double b) {  // of axes: modulo pi
  double d = std::fmod(std::abs(a - b), kPi);
  return std::min(d, kPi - d);
}

// A bright elliptic Gaussian blob: exp(-x^T C^-1 x / 2), C with axes sigma_major, sigma_minor.
cv::Mat EllipticBlob(int size, double sigma_major, double sigma_minor, double angle) {
  cv::Mat img(size, size, CV_32F);
  const double c = std::cos(angle), s = std::sin(angle);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double dx = x - size / 2, dy = y - size / 2;
      const double along = c * dx + s * dy, across = -s * dx + c * dy;
      const double q = along * along / (sigma_major * sigma_major) + across * across / (sigma_minor * sigma_minor);
      img.at<float>(y, x) = static_cast<float>(40 + 180 * std::exp(-q / 2));
    }
  return img;
}

TEST(AffineShape, FrameOfACircularKeypointIsItsRotation) {
  const Keypoint kp{10, 20, 3, 0.7f, 0, 0};
  const PatchFrame f = KeypointFrame(kp);
  EXPECT_FLOAT_EQ(f.a, std::cos(0.7f));
  EXPECT_FLOAT_EQ(f.c, std::sin(0.7f));
  EXPECT_FLOAT_EQ(f.b, -std::sin(0.7f));
  EXPECT_FLOAT_EQ(f.d, std::cos(0.7f));
}

// S R(phi): determinant 1, A A^T = S^2, and the patch's u axis along the orientation.
TEST(AffineShape, FrameFollowsShapeAndKeepsOrientation) {
  for (double orientation : {0.0, 0.9, -2.5}) {
    const Keypoint kp = Shaped(0, 0, 2, static_cast<float>(orientation), 3.0, 0.4);
    const PatchFrame f = KeypointFrame(kp);
    EXPECT_NEAR(f.a * f.d - f.b * f.c, 1.0, 1e-5);
    const double sxx = kp.shape_xx, sxy = kp.shape_xy, syy = kp.shape_yy;
    EXPECT_NEAR(f.a * f.a + f.b * f.b, sxx * sxx + sxy * sxy, 1e-5);
    EXPECT_NEAR(f.a * f.c + f.b * f.d, sxx * sxy + sxy * syy, 1e-5);
    EXPECT_NEAR(f.c * f.c + f.d * f.d, sxy * sxy + syy * syy, 1e-5);
    EXPECT_NEAR(std::atan2(f.c, f.a), orientation, 1e-5);
  }
}

// A ramp is sampled exactly, so each sample of an affine patch can be checked
// against image point = centre + (k sigma / 2) A (u, v).
TEST(AffineShape, SamplerFollowsTheAffineFrameExactly) {
  const double a = 0.17, b = 0.11, c = 60;
  cv::Mat ramp(400, 400, CV_32F);
  for (int y = 0; y < ramp.rows; ++y)
    for (int x = 0; x < ramp.cols; ++x) ramp.at<float>(y, x) = static_cast<float>(a * x + b * y + c);
  const Keypoints kps = {Shaped(200, 190, 2.5f, 0.6f, 3.5, -0.3), Shaped(210.5f, 205.25f, 5, -1.2f, 2, 1.1)};
  ScaleSpace ss(ramp, MaxScale(kps));
  PatchSamplerOptions options;
  std::vector<float> out(kps.size() * 1024);
  SamplePatches(ss, kps, options, out.data());
  for (size_t i = 0; i < kps.size(); ++i) {
    const PatchFrame f = KeypointFrame(kps[i]);
    const double half = options.window_k * kps[i].scale / 2;
    double max_err = 0;
    for (int r = 0; r < 32; ++r)
      for (int col = 0; col < 32; ++col) {
        const double u = -1.0 + col / 16.0, v = -1.0 + r / 16.0;
        const double x = kps[i].x + half * (f.a * u + f.b * v), y = kps[i].y + half * (f.c * u + f.d * v);
        max_err = std::max(max_err, std::abs(out[i * 1024 + r * 32 + col] - (a * x + b * y + c)));
      }
    EXPECT_LT(max_err, 2e-3) << "keypoint " << i;
  }
}

// The fixed point of the adaptation on an elliptic Gaussian blob is the blob's
// own ellipse: axes in the blob's ratio, along its axes. Slightly rounder: the
// level the windows come from has an isotropic image blur of a quarter sigma
// (sigma^2 / 16 added to both axes' variances: ratio 3 reads as 2.78).
TEST(AffineShape, RecoversTheEllipseOfAnEllipticBlob) {
  struct Case { double major, minor, angle; };
  for (Case cs : {Case{8, 4, 0.5}, Case{9, 3, -1.1}, Case{6, 4, 1.4}}) {
    const cv::Mat img = EllipticBlob(240, cs.major, cs.minor, cs.angle);
    Keypoints kps = {{120, 120, static_cast<float>(std::sqrt(cs.major * cs.minor)), 0.3f, 0, 0}};
    const AffineShapeStats stats = EstimateAffineShapes(img, AffineShapeOptions{}, &kps);
    ASSERT_EQ(stats.converged, 1u) << cs.major << "/" << cs.minor;
    EXPECT_NEAR(AxisRatio(kps[0]), cs.major / cs.minor, 0.1 * cs.major / cs.minor) << cs.major << "/" << cs.minor;
    EXPECT_LT(AngleDifference(MajorAngle(kps[0]), cs.angle), 0.05) << cs.major << "/" << cs.minor;
    // Position and scale are the detector's.
    EXPECT_EQ(kps[0].x, 120);
    EXPECT_EQ(kps[0].scale, static_cast<float>(std::sqrt(cs.major * cs.minor)));
  }
}

TEST(AffineShape, CircularBlobStaysCircular) {
  const cv::Mat img = EllipticBlob(200, 5, 5, 0);
  Keypoints kps = {{100, 100, 5, 0, 0, 0}};
  EXPECT_EQ(EstimateAffineShapes(img, AffineShapeOptions{}, &kps).converged, 1u);
  EXPECT_LT(AxisRatio(kps[0]), 1.05);
}

// No gradient, or an edge (infinitely anisotropic): the keypoint keeps its circular frame.
TEST(AffineShape, FlatWindowsAndEdgesKeepTheSimilarityFrame) {
  Keypoints flat = {{50, 50, 3, 0, 0, 0}};
  const cv::Mat grey(100, 100, CV_8U, cv::Scalar(90));
  const AffineShapeStats a = EstimateAffineShapes(grey, AffineShapeOptions{}, &flat);
  EXPECT_EQ(a.flat, 1u);
  EXPECT_FALSE(flat[0].HasAffineShape());
  cv::Mat edge(120, 120, CV_32F, cv::Scalar(20));
  edge.colRange(60, 120).setTo(200);
  cv::GaussianBlur(edge, edge, cv::Size(0, 0), 1.5);
  Keypoints on_edge = {{60, 60, 3, 0, 0, 0}};
  const AffineShapeStats b = EstimateAffineShapes(edge, AffineShapeOptions{}, &on_edge);
  EXPECT_EQ(b.converged, 0u);
  EXPECT_FALSE(on_edge[0].HasAffineShape());
}

// Blob features with a satellite blob (which gives them an orientation), on a
// grid: feature i at (120 + 80 (i % 3), 160 + 80 (i / 3)).
cv::Mat SatelliteBlobs() {
  cv::Mat img(400, 400, CV_32F, cv::Scalar(60));
  for (int i = 0; i < 6; ++i) {
    const double cx = 120 + 80 * (i % 3), cy = 160 + 80 * (i / 3), t = 1.1 * i;
    const double sx = cx + 10 * std::cos(t), sy = cy + 10 * std::sin(t);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy), s2 = (x - sx) * (x - sx) + (y - sy) * (y - sy);
        img.at<float>(y, x) += static_cast<float>(120 * std::exp(-d2 / 72) + 100 * std::exp(-s2 / 32));
      }
  }
  return img;
}

// What the shapes are for: under an affine warp, the shapes and the
// re-measured orientations of corresponding keypoints follow the warp (they
// are covariant), so the patches cut on them agree.
TEST(AffineShape, ShapesAndOrientationsFollowAnAffineWarp) {
  const cv::Mat img = SatelliteBlobs();
  // A0 = R(25 deg) diag(1.6, 1 / 1.6) R(-25 deg) about (200, 200): determinant 1,
  // so a keypoint keeps its scale.
  const double t = 25 * kPi / 180, l1 = 1.6, l2 = 1 / 1.6, c = std::cos(t), s = std::sin(t);
  const double m00 = l1 * c * c + l2 * s * s, m01 = (l1 - l2) * c * s, m11 = l1 * s * s + l2 * c * c;
  cv::Mat M = (cv::Mat_<double>(2, 3) << m00, m01, 200 - 200 * (m00 + m01), m01, m11, 200 - 200 * (m01 + m11));
  cv::Mat warped;
  cv::warpAffine(img, warped, M, img.size(), cv::INTER_CUBIC, cv::BORDER_REPLICATE);
  auto mapped_direction = [&](double o) {
    return std::atan2(m01 * std::cos(o) + m11 * std::sin(o), m00 * std::cos(o) + m01 * std::sin(o));
  };
  Keypoints src, dst;
  for (int i = 0; i < 6; ++i) {
    Keypoint kp{static_cast<float>(120 + 80 * (i % 3)), static_cast<float>(160 + 80 * (i / 3)), 6, 1.1f * i, 0, 0};
    Keypoint q = kp;
    q.x = static_cast<float>(m00 * kp.x + m01 * kp.y + M.at<double>(0, 2));
    q.y = static_cast<float>(m01 * kp.x + m11 * kp.y + M.at<double>(1, 2));
    q.orientation = static_cast<float>(mapped_direction(kp.orientation));
    src.push_back(kp);
    dst.push_back(q);
  }
  Keypoints src_shaped = src, dst_shaped = dst;
  ASSERT_EQ(EstimateAffineShapes(img, AffineShapeOptions{}, &src_shaped).converged, src.size());
  ASSERT_EQ(EstimateAffineShapes(warped, AffineShapeOptions{}, &dst_shaped).converged, dst.size());
  std::vector<double> orientation_errors;
  for (size_t i = 0; i < src.size(); ++i) {
    // S_dst^2 ~ A0 S_src^2 A0^T (both of determinant 1).
    const Keypoint& a = src_shaped[i];
    const double p00 = a.shape_xx * a.shape_xx + a.shape_xy * a.shape_xy;
    const double p01 = a.shape_xx * a.shape_xy + a.shape_xy * a.shape_yy;
    const double p11 = a.shape_xy * a.shape_xy + a.shape_yy * a.shape_yy;
    const double q00 = m00 * (m00 * p00 + m01 * p01) + m01 * (m00 * p01 + m01 * p11);
    const double q01 = m01 * (m00 * p00 + m01 * p01) + m11 * (m00 * p01 + m01 * p11);
    const double q11 = m01 * (m01 * p00 + m11 * p01) + m11 * (m01 * p01 + m11 * p11);
    const Keypoint& b = dst_shaped[i];
    EXPECT_NEAR(b.shape_xx * b.shape_xx + b.shape_xy * b.shape_xy, q00, 0.1 * q00) << "feature " << i;
    EXPECT_NEAR(b.shape_xx * b.shape_xy + b.shape_xy * b.shape_yy, q01, 0.1 * std::max(q00, q11)) << "feature " << i;
    EXPECT_NEAR(b.shape_xy * b.shape_xy + b.shape_yy * b.shape_yy, q11, 0.1 * q11) << "feature " << i;
    orientation_errors.push_back(std::abs(std::remainder(b.orientation - mapped_direction(a.orientation), 2 * kPi)));
  }
  // Re-measured orientations follow the warp (SIFT's, from circular windows,
  // would not); the histogram peak moves with the small shape errors.
  std::sort(orientation_errors.begin(), orientation_errors.end());
  EXPECT_LT(orientation_errors[orientation_errors.size() / 2], 0.15);
  EXPECT_LT(orientation_errors.back(), 0.6);
  auto mean_correlation = [&](const Keypoints& a, const Keypoints& b) {
    PatchSamplerOptions options;
    options.standardize = true;
    std::vector<float> pa(a.size() * 1024), pb(b.size() * 1024);
    SamplePatches(ScaleSpace(img, MaxScale(a) * 2), a, options, pa.data());
    SamplePatches(ScaleSpace(warped, MaxScale(b) * 2), b, options, pb.data());
    double sum = 0;
    for (size_t i = 0; i < pa.size(); ++i) sum += pa[i] * pb[i];
    return sum / pa.size();
  };
  EXPECT_GT(mean_correlation(src_shaped, dst_shaped), 0.95);
}

TEST(AffineShape, OptionsCheck) {
  AffineShapeOptions o;
  o.Check();
  o.convergence = 1;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.max_axis_ratio = 1;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.window = 4;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace geodesc
