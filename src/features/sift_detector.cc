#include "features/sift_detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "util/error.h"

namespace geodesc {

void SiftDetectorOptions::Check() const {
  geodesc::Check(max_keypoints >= -1, "--max-keypoints must be >= 0, or -1 for all keypoints (got " +
                                         std::to_string(max_keypoints) + ")");
  geodesc::Check(octave_layers >= 1 && octave_layers <= 10, "SIFT octave layers must be in [1, 10]");
  geodesc::Check(contrast_threshold >= 0 && edge_threshold > 0 && sigma > 0,
                 "SIFT thresholds must be positive");
  geodesc::Check(tile_above_megapixels >= 0 && std::isfinite(tile_above_megapixels) && tile_size >= 64,
                 "SIFT tiling: tile_above_megapixels >= 0 and tile_size >= 64 required");
}

KeypointSelection ParseKeypointSelection(const std::string& name) {
  if (name == "scale") return KeypointSelection::kLargestScale;
  if (name == "response") return KeypointSelection::kStrongestResponse;
  throw Error("keypoint selection '" + name + "': expected scale or response");
}

const char* KeypointSelectionName(KeypointSelection selection) {
  return selection == KeypointSelection::kLargestScale ? "scale" : "response";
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

namespace {

std::vector<cv::KeyPoint> DetectWhole(const cv::Ptr<cv::SIFT>& sift, const cv::Mat& gray) {
  std::vector<cv::KeyPoint> keypoints;
  sift->detect(gray, keypoints);
  return keypoints;
}

// See DetectSiftKeypoints for the layout and why it finds the same keypoints.
std::vector<cv::KeyPoint> DetectTiled(const cv::Ptr<cv::SIFT>& sift, const cv::Mat& gray,
                                      const SiftDetectorOptions& options) {
  const int w = gray.cols, h = gray.rows, tile = options.tile_size;
  int factor = 2;
  while (std::max(w, h) > 2 * tile * factor) factor *= 2;
  const double split = options.sigma * factor;  // scale at which the downscaled image takes over
  const int margin = 16 * factor;
  std::vector<cv::KeyPoint> out;
  for (int ty = 0; ty < h; ty += tile) {
    for (int tx = 0; tx < w; tx += tile) {
      const cv::Rect own(tx, ty, std::min(tile, w - tx), std::min(tile, h - ty));
      const cv::Rect roi = cv::Rect(tx - margin, ty - margin, own.width + 2 * margin, own.height + 2 * margin) &
                           cv::Rect(0, 0, w, h);
      for (cv::KeyPoint kp : DetectWhole(sift, gray(roi))) {
        kp.pt.x += static_cast<float>(roi.x);
        kp.pt.y += static_cast<float>(roi.y);
        if (kp.size / 2 >= split || kp.pt.x < own.x || kp.pt.x >= own.x + own.width || kp.pt.y < own.y ||
            kp.pt.y >= own.y + own.height)
          continue;
        out.push_back(kp);
      }
    }
  }
  cv::Mat small;
  const cv::Size small_size(std::max(1, (w + factor / 2) / factor), std::max(1, (h + factor / 2) / factor));
  cv::resize(gray, small, small_size, 0, 0, cv::INTER_AREA);
  const float sx = static_cast<float>(w) / small.cols, sy = static_cast<float>(h) / small.rows;
  for (cv::KeyPoint kp : DetectWhole(sift, small)) {
    // Pixel centres: small pixel i covers image pixels [i * s, (i + 1) * s).
    kp.pt.x = (kp.pt.x + 0.5f) * sx - 0.5f;
    kp.pt.y = (kp.pt.y + 0.5f) * sy - 0.5f;
    kp.size *= 0.5f * (sx + sy);
    if (kp.size / 2 < split) continue;
    kp.octave = SiftOctave(kp.size / 2, options.octave_layers);  // the octave in the full image
    out.push_back(kp);
  }
  return out;
}

}  // namespace

Keypoints DetectSiftKeypoints(const cv::Mat& gray, const SiftDetectorOptions& options) {
  options.Check();
  Check(!gray.empty() && gray.type() == CV_8UC1, "SIFT detection needs an 8-bit grayscale image");
  if (options.max_keypoints == 0) return {};
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(0, options.octave_layers, options.contrast_threshold,
                                            options.edge_threshold, options.sigma);
  const bool tiled = options.tile_above_megapixels > 0 &&
                     static_cast<double>(gray.cols) * gray.rows > options.tile_above_megapixels * 1e6;
  const std::vector<cv::KeyPoint> cv_keypoints = tiled ? DetectTiled(sift, gray, options) : DetectWhole(sift, gray);
  Keypoints keypoints;
  keypoints.reserve(cv_keypoints.size());
  for (const cv::KeyPoint& kp : cv_keypoints) {
    Keypoint k = FromCvKeyPoint(kp);
    if (options.upright) k.orientation = 0;
    keypoints.push_back(k);
  }
  SortAndDeduplicate(&keypoints, options.upright);
  const size_t budget = static_cast<size_t>(options.max_keypoints);
  if (options.max_keypoints > 0 && keypoints.size() > budget) {
    if (options.selection == KeypointSelection::kStrongestResponse) {
      // The strongest, then back to the documented order (largest first).
      std::stable_sort(keypoints.begin(), keypoints.end(),
                       [](const Keypoint& a, const Keypoint& b) { return a.response > b.response; });
      keypoints.resize(budget);
      std::stable_sort(keypoints.begin(), keypoints.end(), [](const Keypoint& a, const Keypoint& b) {
        if (a.scale != b.scale) return a.scale > b.scale;
        return a.response > b.response;
      });
    } else {
      keypoints.resize(budget);
    }
  }
  return keypoints;
}

}  // namespace geodesc
