#include "features/affine_shape.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "features/patch_sampler.h"
#include "image/scale_space.h"
#include "util/error.h"

namespace geodesc {

void AffineShapeOptions::Check() const {
  geodesc::Check(max_iterations >= 1 && max_iterations <= 100, "affine shape iterations must be in [1, 100]");
  geodesc::Check(convergence > 0 && convergence < 1, "affine shape convergence must be in (0, 1)");
  geodesc::Check(max_axis_ratio > 1 && std::isfinite(max_axis_ratio), "affine shape axis ratio cap must be > 1");
  geodesc::Check(integration_sigma > 0 && integration_sigma <= 8, "affine integration scale must be in (0, 8] sigmas");
  geodesc::Check(window >= 8 && window <= 64, "affine shape window must be in [8, 64] samples");
}

namespace {

// A symmetric 2x2 matrix [[xx, xy], [xy, yy]].
struct Sym2 {
  double xx = 0, xy = 0, yy = 0;
  double Trace() const { return xx + yy; }
  double Det() const { return xx * yy - xy * xy; }
  // Smaller over larger eigenvalue (both >= 0 for the matrices here).
  double EigenRatio() const {
    const double h = Trace() / 2, r = std::sqrt(std::max(0.0, h * h - Det()));
    return h + r > 0 ? (h - r) / (h + r) : 0;
  }
};

// Square root of a symmetric positive definite 2x2 matrix, in closed form:
// sqrt(P) = (P + sqrt(det P) I) / sqrt(tr P + 2 sqrt(det P)).
Sym2 SqrtSpd(const Sym2& p) {
  const double s = std::sqrt(p.Det()), t = std::sqrt(p.Trace() + 2 * s);
  return {(p.xx + s) / t, p.xy / t, (p.yy + s) / t};
}

// Gaussian-weighted second moments of a window's central-difference gradients.
Sym2 GradientMoments(const float* w, int n, const std::vector<double>& weight) {
  Sym2 m;
  for (int r = 1; r + 1 < n; ++r) {
    for (int c = 1; c + 1 < n; ++c) {
      const double gx = 0.5 * (w[r * n + c + 1] - w[r * n + c - 1]);
      const double gy = 0.5 * (w[(r + 1) * n + c] - w[(r - 1) * n + c]);
      const double k = weight[static_cast<size_t>(r * n + c)];
      m.xx += k * gx * gx;
      m.xy += k * gx * gy;
      m.yy += k * gy * gy;
    }
  }
  return m;
}

// kActive after the last iteration: not converged.
// An n x n Gaussian weight of `sigma` samples about the window's centre (n / 2, n / 2).
std::vector<double> CentredGaussian(int n, double sigma) {
  std::vector<double> weight(static_cast<size_t>(n) * n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double dr = r - n / 2, dc = c - n / 2;
      weight[static_cast<size_t>(r * n + c)] = std::exp(-(dr * dr + dc * dc) / (2 * sigma * sigma));
    }
  return weight;
}

// Windows of `n` x `n` samples spanning `window_k` keypoint sigmas of each
// keypoint's frame, smoothed to one keypoint sigma in that frame. The
// derivative scale must be isotropic in the normalised frame, not in the
// image: an image blur of sigma would add sigma^2 to both axes of a blob and
// make every shape rounder than it is. So the windows come from the level of
// kAffineShapeLevelBlur sigma and are blurred the rest of the way in their own frame.
std::vector<float> NormalisedWindows(const ScaleSpace& scale_space, const Keypoints& keypoints, int n,
                                     double window_k) {
  PatchSamplerOptions sampler;
  sampler.patch_size = n;
  sampler.window_k = window_k;
  sampler.level_blur = kAffineShapeLevelBlur;
  std::vector<float> windows(keypoints.size() * n * n);
  SamplePatches(scale_space, keypoints, sampler, windows.data());
  const double blur = std::sqrt(1 - kAffineShapeLevelBlur * kAffineShapeLevelBlur) * n / window_k;  // window samples
#pragma omp parallel for schedule(static)
  for (long i = 0; i < static_cast<long>(keypoints.size()); ++i) {
    cv::Mat window(n, n, CV_32F, windows.data() + static_cast<size_t>(i) * n * n);
    cv::GaussianBlur(window, window, cv::Size(0, 0), blur, blur, cv::BORDER_REPLICATE);
  }
  return windows;
}

// The dominant gradient orientation of each keypoint's window in its
// normalised (shape) frame, as SIFT measures it in the image: a 36-bin
// histogram of gradient angles weighted by magnitude and a Gaussian of 1.5
// sigma over 4.5 sigma, smoothed, peaks within 80 % of the highest refined by
// a parabola. Of those peaks, the one nearest the keypoint's own orientation
// (seen in the normalised frame) is kept, so that SIFT's several orientations
// of one point stay several. Sets `kp.orientation` to that direction in the image.
void NormalisedOrientations(const ScaleSpace& scale_space, Keypoints* keypoints) {
  constexpr int n = 32, kBins = 36;
  constexpr double kTwoPi = 6.283185307179586, kWindowK = 9;  // +-4.5 sigma
  Keypoints frames = *keypoints;
  for (Keypoint& kp : frames)  // the u axis along S e1: window angles are normalised-frame angles
    kp.orientation = static_cast<float>(std::atan2(kp.shape_xy, kp.shape_xx));
  const std::vector<float> windows = NormalisedWindows(scale_space, frames, n, kWindowK);
  const std::vector<double> weight = CentredGaussian(n, 1.5 * n / kWindowK);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < static_cast<long>(frames.size()); ++i) {
    Keypoint& kp = (*keypoints)[static_cast<size_t>(i)];
    const float* w = windows.data() + static_cast<size_t>(i) * n * n;
    double hist[kBins] = {};
    for (int r = 1; r + 1 < n; ++r)
      for (int c = 1; c + 1 < n; ++c) {
        const double gx = w[r * n + c + 1] - w[r * n + c - 1], gy = w[(r + 1) * n + c] - w[(r - 1) * n + c];
        double angle = std::atan2(gy, gx);
        if (angle < 0) angle += kTwoPi;
        hist[static_cast<int>(angle / kTwoPi * kBins) % kBins] +=
            weight[static_cast<size_t>(r * n + c)] * std::sqrt(gx * gx + gy * gy);
      }
    double smooth[kBins];
    for (int b = 0; b < kBins; ++b)
      smooth[b] = (hist[(b + kBins - 2) % kBins] + hist[(b + 2) % kBins] +
                   4 * (hist[(b + kBins - 1) % kBins] + hist[(b + 1) % kBins]) + 6 * hist[b]) / 16;
    const double top = *std::max_element(smooth, smooth + kBins);
    if (!(top > 0)) continue;
    // The keypoint's own direction in window coordinates: F^-1 d, F the window's frame (det 1).
    const PatchFrame f = KeypointFrame(frames[static_cast<size_t>(i)]);
    const double cs = std::cos(kp.orientation), sn = std::sin(kp.orientation);
    const double own = std::atan2(-f.c * cs + f.a * sn, f.d * cs - f.b * sn);
    double best = 0, best_gap = INFINITY;
    for (int b = 0; b < kBins; ++b) {
      const double l = smooth[(b + kBins - 1) % kBins], m = smooth[b], rr = smooth[(b + 1) % kBins];
      if (m < 0.8 * top || m <= l || m <= rr) continue;
      const double peak = (b + 0.5 + 0.5 * (l - rr) / (l - 2 * m + rr)) * kTwoPi / kBins;
      const double gap = std::abs(std::remainder(peak - own, kTwoPi));
      if (gap < best_gap) best_gap = gap, best = peak;
    }
    // The peak's direction in the image: F (cos, sin).
    kp.orientation = static_cast<float>(std::atan2(f.c * std::cos(best) + f.d * std::sin(best),
                                                   f.a * std::cos(best) + f.b * std::sin(best)));
  }
}

enum class ShapeState : uint8_t { kActive, kConverged, kTooAnisotropic, kFlat };

}  // namespace

double AxisRatio(const Keypoint& kp) {
  const Sym2 s{kp.shape_xx, kp.shape_xy, kp.shape_yy};
  const double r = s.EigenRatio();
  return r > 0 ? 1 / r : INFINITY;
}

AffineShapeStats EstimateAffineShapes(const ScaleSpace& scale_space, const AffineShapeOptions& options,
                                      Keypoints* keypoints) {
  options.Check();
  const int n = options.window;
  const size_t area = static_cast<size_t>(n) * n;
  // The window reaches three integration sigmas.
  const double window_k = 6 * options.integration_sigma;
  const std::vector<double> weight = CentredGaussian(n, options.integration_sigma * n / window_k);

  Keypoints current = *keypoints;
  for (Keypoint& kp : current) kp.shape_xx = 1, kp.shape_xy = 0, kp.shape_yy = 1;
  std::vector<ShapeState> state(current.size(), ShapeState::kActive);
  std::vector<size_t> active(current.size());
  for (size_t i = 0; i < active.size(); ++i) active[i] = i;
  for (int iteration = 0; iteration < options.max_iterations && !active.empty(); ++iteration) {
    Keypoints batch(active.size());
    for (size_t j = 0; j < active.size(); ++j) batch[j] = current[active[j]];
    const std::vector<float> windows = NormalisedWindows(scale_space, batch, n, window_k);
#pragma omp parallel for schedule(static)
    for (long j = 0; j < static_cast<long>(batch.size()); ++j) {
      const size_t i = active[static_cast<size_t>(j)];
      const Sym2 m = GradientMoments(windows.data() + static_cast<size_t>(j) * area, n, weight);
      if (!(m.Det() > 1e-12 * m.Trace() * m.Trace()) || m.Trace() < 1e-9) {
        state[i] = ShapeState::kFlat;
        continue;
      }
      if (m.EigenRatio() >= options.convergence) {
        state[i] = ShapeState::kConverged;
        continue;
      }
      // M is A^T M_image A up to a factor, so the ellipse that makes the image's
      // moments isotropic is S^2 ~ A M^-1 A^T; S of determinant 1.
      const PatchFrame f = KeypointFrame(current[i]);
      const double det = m.Det();
      const Sym2 inv{m.yy / det, -m.xy / det, m.xx / det};
      const double ixx = f.a * inv.xx + f.b * inv.xy, ixy = f.a * inv.xy + f.b * inv.yy;
      const double iyx = f.c * inv.xx + f.d * inv.xy, iyy = f.c * inv.xy + f.d * inv.yy;
      const Sym2 p{ixx * f.a + ixy * f.b, ixx * f.c + ixy * f.d, iyx * f.c + iyy * f.d};
      Sym2 s = SqrtSpd(p);
      const double norm = 1 / std::sqrt(s.Det());
      s = {s.xx * norm, s.xy * norm, s.yy * norm};
      if (1 / s.EigenRatio() > options.max_axis_ratio) {
        state[i] = ShapeState::kTooAnisotropic;
        continue;
      }
      current[i].shape_xx = static_cast<float>(s.xx);
      current[i].shape_xy = static_cast<float>(s.xy);
      current[i].shape_yy = static_cast<float>(s.yy);
    }
    std::vector<size_t> still;
    for (size_t i : active)
      if (state[i] == ShapeState::kActive) still.push_back(i);
    active.swap(still);
  }

  AffineShapeStats stats;
  for (size_t i = 0; i < current.size(); ++i) {
    Keypoint& kp = (*keypoints)[i];
    kp.shape_xx = 1, kp.shape_xy = 0, kp.shape_yy = 1;
    switch (state[i]) {
      case ShapeState::kConverged:
        ++stats.converged;
        kp.shape_xx = current[i].shape_xx, kp.shape_xy = current[i].shape_xy, kp.shape_yy = current[i].shape_yy;
        break;
      case ShapeState::kActive: ++stats.not_converged; break;
      case ShapeState::kTooAnisotropic: ++stats.too_anisotropic; break;
      case ShapeState::kFlat: ++stats.flat; break;
    }
  }
  if (options.normalised_orientation) {
    Keypoints shaped;
    std::vector<size_t> where;
    for (size_t i = 0; i < keypoints->size(); ++i)
      if ((*keypoints)[i].HasAffineShape()) shaped.push_back((*keypoints)[i]), where.push_back(i);
    NormalisedOrientations(scale_space, &shaped);
    for (size_t j = 0; j < shaped.size(); ++j) (*keypoints)[where[j]].orientation = shaped[j].orientation;
  }
  return stats;
}

AffineShapeStats EstimateAffineShapes(const cv::Mat& gray, const AffineShapeOptions& options, Keypoints* keypoints) {
  if (keypoints->empty()) return {};
  const ScaleSpace scale_space(gray, kAffineShapeLevelBlur * MinScale(*keypoints), MaxScale(*keypoints));
  return EstimateAffineShapes(scale_space, options, keypoints);
}

}  // namespace geodesc
