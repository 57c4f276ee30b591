#include "evaluation/synthetic_pairs.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "util/error.h"

namespace geodesc {

void SyntheticWarpOptions::Check() const {
  geodesc::Check(max_rotation_deg >= 0 && max_rotation_deg <= 180, "synthetic warps: rotation must be in [0, 180] degrees");
  geodesc::Check(max_scale_log2 >= 0 && max_scale_log2 <= 2, "synthetic warps: scale (log2) must be in [0, 2]");
  geodesc::Check(max_corner_shift >= 0 && max_corner_shift < 0.25, "synthetic warps: corner shift must be in [0, 0.25)");
  geodesc::Check(max_gain >= 0 && max_gain < 1, "synthetic warps: gain must be in [0, 1)");
  geodesc::Check(max_offset >= 0 && max_offset <= 128, "synthetic warps: offset must be in [0, 128]");
  geodesc::Check(noise_sigma >= 0 && noise_sigma <= 64, "synthetic warps: noise must be in [0, 64]");
}

cv::Mat RandomHomography(cv::Size size, const SyntheticWarpOptions& options, std::mt19937_64* rng) {
  options.Check();
  auto uniform = [&](double a) { return std::uniform_real_distribution<double>(-a, a)(*rng); };
  const double angle = uniform(options.max_rotation_deg) * CV_PI / 180.0;
  const double scale = std::exp2(uniform(options.max_scale_log2));
  const double cx = 0.5 * (size.width - 1), cy = 0.5 * (size.height - 1);
  const double shift = options.max_corner_shift * std::min(size.width, size.height);
  const double c = std::cos(angle) * scale, s = std::sin(angle) * scale;
  std::vector<cv::Point2f> from = {{0.f, 0.f}, {static_cast<float>(size.width - 1), 0.f},
                                   {static_cast<float>(size.width - 1), static_cast<float>(size.height - 1)},
                                   {0.f, static_cast<float>(size.height - 1)}};
  std::vector<cv::Point2f> to;
  for (const cv::Point2f& p : from) {
    const double x = p.x - cx, y = p.y - cy;
    to.emplace_back(static_cast<float>(c * x - s * y + cx + uniform(shift)),
                    static_cast<float>(s * x + c * y + cy + uniform(shift)));
  }
  cv::Mat H = cv::getPerspectiveTransform(from, to);
  H.convertTo(H, CV_64F);
  return H / H.at<double>(2, 2);
}

SyntheticPair MakeSyntheticPair(const cv::Mat& gray, const SyntheticWarpOptions& options, uint64_t seed) {
  Check(!gray.empty() && gray.type() == CV_8UC1, "synthetic pair: needs an 8-bit grayscale image");
  Check(gray.cols >= 32 && gray.rows >= 32, "synthetic pair: the image must be at least 32 x 32");
  std::mt19937_64 rng(seed);
  SyntheticPair p;
  p.a = gray;
  p.H = RandomHomography(gray.size(), options, &rng);
  cv::Mat warped;
  cv::warpPerspective(gray, warped, p.H, gray.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  const double gain = 1 + std::uniform_real_distribution<double>(-options.max_gain, options.max_gain)(rng);
  const double offset = std::uniform_real_distribution<double>(-options.max_offset, options.max_offset)(rng);
  cv::Mat f;
  warped.convertTo(f, CV_32F, gain, offset);
  if (options.noise_sigma > 0) {
    cv::Mat noise(f.size(), CV_32F);
    cv::RNG cv_rng(rng());
    cv_rng.fill(noise, cv::RNG::NORMAL, 0, options.noise_sigma);
    f += noise;
  }
  f.convertTo(p.b, CV_8U);  // saturates to [0, 255]
  return p;
}

cv::Mat LimitImageSide(const cv::Mat& gray, int max_side) {
  const int side = std::max(gray.cols, gray.rows);
  if (max_side <= 0 || side <= max_side) return gray;
  const double f = static_cast<double>(max_side) / side;
  cv::Mat out;
  cv::resize(gray, out, cv::Size(std::max(1, static_cast<int>(std::lround(gray.cols * f))),
                                 std::max(1, static_cast<int>(std::lround(gray.rows * f)))),
             0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace geodesc
