// A side-by-side picture of two images with lines between matched keypoints
// (inliers green, outliers red if drawn), written as PNG.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "features/keypoint.h"
#include "matching/matcher.h"

namespace geodesc {

cv::Mat DrawMatches(const cv::Mat& image_a, const Keypoints& a, const cv::Mat& image_b, const Keypoints& b,
                    const std::vector<Match>& matches, const std::vector<bool>& inlier, bool draw_outliers,
                    const std::string& caption);

// Writes any image atomically (PNG/JPEG by extension); throws Error on failure.
void WriteImageAtomic(const std::string& path, const cv::Mat& image);

}  // namespace geodesc
