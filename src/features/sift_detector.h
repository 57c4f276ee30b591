// SIFT keypoints with the GeoDesc reference settings (reference §1): OpenCV
// SIFT, 3 layers per octave, contrast threshold 0.0067, edge threshold 10,
// sigma 1.6; a keypoint budget that keeps the largest keypoints (whole octaves
// first, as the reference selects by size), duplicates removed.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/types.hpp>

#include "features/keypoint.h"

namespace geodesc {

struct SiftDetectorOptions {
  int max_keypoints = 8192;  // 0 keeps none; negative keeps all
  bool upright = false;      // orientation 0 for every keypoint
  int octave_layers = 3;
  double contrast_threshold = 0.0067;
  double edge_threshold = 10;
  double sigma = 1.6;
  void Check() const;
};

// Detects keypoints in an 8-bit grayscale image, sorted by scale, largest first.
Keypoints DetectSiftKeypoints(const cv::Mat& gray, const SiftDetectorOptions& options);

// Sorts by scale (largest first, ties by response) and removes duplicates:
// same (x, y, scale, orientation); when upright, same (x, y, scale).
void SortAndDeduplicate(Keypoints* keypoints, bool upright);

// Conversions to and from cv::KeyPoint (size = 2 sigma, angle in degrees). A
// keypoint without OpenCV octave information gets one derived from its scale,
// so that cv::SIFT::compute can describe it.
cv::KeyPoint ToCvKeyPoint(const Keypoint& kp, int octave_layers = 3);
Keypoint FromCvKeyPoint(const cv::KeyPoint& kp);
int SiftOctave(float scale, int octave_layers = 3);  // packed OpenCV octave word

}  // namespace geodesc
