#include "image/scale_space.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "util/error.h"

namespace geodesc {

void ScaleSpaceOptions::Check() const {
  geodesc::Check(min_sigma > 0 && levels_per_octave > 0 && assumed_blur >= 0 &&
                     assumed_blur < min_sigma && base_sigma >= min_sigma,
                 "invalid scale-space options");
}

namespace {

// Blurs `src` (whose pixels are `step` image pixels wide) from blur `from` to
// blur `to` (both in image pixels).
cv::Mat BlurTo(const cv::Mat& src, double from, double to, int step) {
  double inc = std::sqrt(std::max(to * to - from * from, 0.0)) / step;
  if (inc < 1e-3) return src.clone();
  cv::Mat dst;
  cv::GaussianBlur(src, dst, cv::Size(), inc, inc, cv::BORDER_REPLICATE);
  return dst;
}

cv::Mat Decimate(const cv::Mat& src) {
  // Every second pixel: level pixel i is exactly source pixel 2i, for odd sizes
  // too (cv::resize would stretch the grid slightly there).
  cv::Mat dst((src.rows + 1) / 2, (src.cols + 1) / 2, CV_32F);
  for (int y = 0; y < dst.rows; ++y) {
    const float* s = src.ptr<float>(2 * y);
    float* d = dst.ptr<float>(y);
    for (int x = 0; x < dst.cols; ++x) d[x] = s[2 * static_cast<size_t>(x)];
  }
  return dst;
}

}  // namespace

ScaleSpace::ScaleSpace(const cv::Mat& gray, double max_sigma, const ScaleSpaceOptions& options)
    : ScaleSpace(gray, 0.0, max_sigma, options) {}

ScaleSpace::ScaleSpace(const cv::Mat& gray, double min_sigma, double max_sigma, const ScaleSpaceOptions& options)
    : options_(options), width_(gray.cols), height_(gray.rows) {
  options.Check();
  Check(!gray.empty() && gray.channels() == 1, "scale space needs a one-channel image");
  Check(!(min_sigma > max_sigma), "scale space: min_sigma must not exceed max_sigma");
  first_level_ = std::max(0, ChainLevel(min_sigma));
  cv::Mat base;
  gray.convertTo(base, CV_32F);
  const int n = options.levels_per_octave;
  // Level 0 at full resolution; `prev` walks the chain, kept levels are copies of it.
  ScaleLevel prev{BlurTo(base, options.assumed_blur, options.min_sigma, 1), options.min_sigma, 1};
  base.release();
  int l = 0;
  for (;; ++l) {
    if (l >= first_level_) levels_.push_back(prev);  // shares the pixels (cv::Mat is counted)
    if (prev.sigma >= max_sigma) break;
    if (std::min(prev.image.cols, prev.image.rows) < 8) break;
    double sigma = options.min_sigma * std::pow(2.0, static_cast<double>(l + 1) / n);
    // SIFT's octave for this blur; octaves <= 0 stay at full resolution.
    int octave = static_cast<int>(std::floor(std::log2(sigma / options.base_sigma) + 1e-9));
    int step = octave <= 0 ? 1 : (1 << octave);
    cv::Mat blurred = BlurTo(prev.image, prev.sigma, sigma, prev.step);
    if (step > prev.step) blurred = Decimate(blurred);
    prev = {blurred, sigma, step};
  }
  if (levels_.empty()) {  // the image ran out of size below min_sigma: keep the coarsest
    levels_.push_back(prev);
    first_level_ = l;
  }
}

int ScaleSpace::ChainLevel(double sigma) const {
  if (!(sigma > options_.min_sigma)) return 0;
  return static_cast<int>(std::lround(std::log2(sigma / options_.min_sigma) * options_.levels_per_octave));
}

int ScaleSpace::NearestLevel(double sigma) const {
  return std::min(std::max(ChainLevel(sigma) - first_level_, 0), num_levels() - 1);
}

}  // namespace geodesc
