// Interest regions for building HPatches-style patch sets (the HPatches recipe:
// DoG, Hessian and Harris detections on the reference image). Kept simple:
//  * DoG: OpenCV SIFT's detector; scale = KeyPoint::size / 2.
//  * Hessian: 3-D maxima (space and scale) of the scale-normalised determinant
//    of the Hessian, sigma^4 (Lxx Lyy - Lxy^2), over sigma = 2 * 2^(i/2), i = 0..6.
//  * Harris: 3-D maxima of the scale-normalised Harris measure det - 0.04 tr^2
//    of the second-moment matrix (derivatives at 0.7 sigma, integration at
//    sigma), same sigmas; scale = the integration sigma (not Harris-Laplace).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace geodesc {

enum class RegionDetector { kDoG = 0, kHessian = 1, kHarris = 2 };
const char* RegionDetectorName(RegionDetector d);

struct DetectedRegion {
  float x = 0, y = 0;  // OpenCV pixel convention
  float scale = 1;     // sigma, pixels
  float response = 0;
  RegionDetector detector = RegionDetector::kDoG;
};

// The `max_per_detector` strongest regions of each detector on `gray` (CV_8U),
// strongest first within a detector.
std::vector<DetectedRegion> DetectRegions(const cv::Mat& gray, RegionDetector detector, size_t max_per_detector);

}  // namespace geodesc
