#include "evaluation/patch_orientation.h"

#include <array>
#include <cmath>

#include "util/error.h"

namespace geodesc {

double DominantGradientOrientation(const cv::Mat& patch, double sigma_px) {
  Check(patch.type() == CV_8UC1 && patch.rows == patch.cols && patch.rows >= 3,
        "orientation: needs a square 8-bit patch");
  Check(sigma_px > 0, "orientation: sigma must be positive");
  constexpr int kBins = 36;
  const double c = (patch.cols - 1) / 2.0, w = 1.5 * sigma_px;
  // SIFT's window: 3 x the weighting sigma, cut to the patch.
  const double r2 = std::pow(std::min(3 * w, c - 1), 2);
  std::array<double, kBins> hist{};
  for (int y = 1; y < patch.rows - 1; ++y)
    for (int x = 1; x < patch.cols - 1; ++x) {
      double d2 = (x - c) * (x - c) + (y - c) * (y - c);
      if (d2 > r2) continue;
      double gx = patch.at<uint8_t>(y, x + 1) - patch.at<uint8_t>(y, x - 1);
      double gy = patch.at<uint8_t>(y + 1, x) - patch.at<uint8_t>(y - 1, x);
      double mag = std::hypot(gx, gy);
      if (mag == 0) continue;
      double a = std::atan2(gy, gx);  // (-pi, pi]
      // Split between the two nearest bin centres (-pi + (b + 0.5) 2 pi / 36), so
      // that the peak does not snap to a bin.
      double f = (a + M_PI) / (2 * M_PI) * kBins - 0.5, lo = std::floor(f);
      int b0 = (static_cast<int>(lo) + kBins) % kBins, b1 = (b0 + 1) % kBins;
      double weight = mag * std::exp(-d2 / (2 * w * w));
      hist[static_cast<size_t>(b0)] += (1 - (f - lo)) * weight;
      hist[static_cast<size_t>(b1)] += (f - lo) * weight;
    }
  // Two passes of a [1 1 1] / 3 box: the smoothing SIFT implementations use.
  for (int pass = 0; pass < 2; ++pass) {
    std::array<double, kBins> s{};
    for (int b = 0; b < kBins; ++b)
      s[static_cast<size_t>(b)] = (hist[static_cast<size_t>((b + kBins - 1) % kBins)] + hist[static_cast<size_t>(b)] +
                                   hist[static_cast<size_t>((b + 1) % kBins)]) / 3;
    hist = s;
  }
  int peak = 0;
  for (int b = 1; b < kBins; ++b)
    if (hist[static_cast<size_t>(b)] > hist[static_cast<size_t>(peak)]) peak = b;
  if (hist[static_cast<size_t>(peak)] <= 0) return 0;
  double l = hist[static_cast<size_t>((peak + kBins - 1) % kBins)], m = hist[static_cast<size_t>(peak)],
         r = hist[static_cast<size_t>((peak + 1) % kBins)];
  double denom = l - 2 * m + r, offset = denom < 0 ? 0.5 * (l - r) / denom : 0;
  double a = -M_PI + (peak + 0.5 + offset) * 2 * M_PI / kBins;
  return a > M_PI ? a - 2 * M_PI : a;
}

}  // namespace geodesc
