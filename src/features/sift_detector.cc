#include "features/sift_detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>

#include "util/error.h"

namespace geodesc {

void SiftDetectorOptions::Check() const {
  geodesc::Check(octave_layers >= 1 && octave_layers <= 10, "SIFT octave layers must be in [1, 10]");
  geodesc::Check(contrast_threshold >= 0 && edge_threshold > 0 && sigma > 0,
                 "SIFT thresholds must be positive");
}

int SiftOctave(float scale, int octave_layers) {
  // scale = 1.6 * 2^(octave + (layer + offset) / layers); offset in [-0.5, 0.5].
  double t = std::log2(std::max(scale, 1e-3f) / 1.6) * octave_layers;
  int total = static_cast<int>(std::lround(t));
  int octave = static_cast<int>(std::floor(static_cast<double>(total) / octave_layers));
  int layer = total - octave * octave_layers;
  octave = std::max(octave, -1);
  if (total < -octave_layers) layer = 0;
  // cv::SIFT accepts layers up to octave_layers + 2 only.
  return (octave & 255) | ((layer & 255) << 8) | (128 << 16);
}

cv::KeyPoint ToCvKeyPoint(const Keypoint& kp, int octave_layers) {
  cv::KeyPoint cv_kp(kp.x, kp.y, 2.0f * kp.scale,
                     static_cast<float>(kp.orientation * 180.0 / M_PI), kp.response);
  cv_kp.octave = kp.octave != 0 ? kp.octave : SiftOctave(kp.scale, octave_layers);
  if (cv_kp.angle < 0) cv_kp.angle += 360.0f;
  if (cv_kp.angle >= 360.0f) cv_kp.angle -= 360.0f;
  return cv_kp;
}

Keypoint FromCvKeyPoint(const cv::KeyPoint& kp) {
  Keypoint out;
  out.x = kp.pt.x;
  out.y = kp.pt.y;
  out.scale = kp.size / 2.0f;
  out.orientation = static_cast<float>(kp.angle * M_PI / 180.0);
  out.response = kp.response;
  out.octave = kp.octave;
  return out;
}

void SortAndDeduplicate(Keypoints* keypoints, bool upright) {
  auto key_less = [upright](const Keypoint& a, const Keypoint& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    if (a.scale != b.scale) return a.scale < b.scale;
    if (!upright && a.orientation != b.orientation) return a.orientation < b.orientation;
    return a.response > b.response;
  };
  auto key_equal = [upright](const Keypoint& a, const Keypoint& b) {
    return a.x == b.x && a.y == b.y && a.scale == b.scale &&
           (upright || a.orientation == b.orientation);
  };
  std::sort(keypoints->begin(), keypoints->end(), key_less);
  keypoints->erase(std::unique(keypoints->begin(), keypoints->end(), key_equal), keypoints->end());
  std::stable_sort(keypoints->begin(), keypoints->end(), [](const Keypoint& a, const Keypoint& b) {
    if (a.scale != b.scale) return a.scale > b.scale;
    return a.response > b.response;
  });
}

Keypoints DetectSiftKeypoints(const cv::Mat& gray, const SiftDetectorOptions& options) {
  options.Check();
  Check(!gray.empty() && gray.type() == CV_8UC1, "SIFT detection needs an 8-bit grayscale image");
  if (options.max_keypoints == 0) return {};
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(0, options.octave_layers, options.contrast_threshold,
                                            options.edge_threshold, options.sigma);
  std::vector<cv::KeyPoint> cv_keypoints;
  sift->detect(gray, cv_keypoints);
  Keypoints keypoints;
  keypoints.reserve(cv_keypoints.size());
  for (const cv::KeyPoint& kp : cv_keypoints) {
    Keypoint k = FromCvKeyPoint(kp);
    if (options.upright) k.orientation = 0;
    keypoints.push_back(k);
  }
  SortAndDeduplicate(&keypoints, options.upright);
  if (options.max_keypoints > 0 && static_cast<int>(keypoints.size()) > options.max_keypoints)
    keypoints.resize(static_cast<size_t>(options.max_keypoints));
  return keypoints;
}

}  // namespace geodesc
