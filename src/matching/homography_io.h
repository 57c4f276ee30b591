// Ground-truth homography files: the 3x3 matrix of an OpenCV FileStorage XML
// (the Oxford copies here, node "H1N") or YAML file, read by our own small
// reader (OpenCV's crashes or hangs on damaged files), or the original Oxford
// plain-text 3x3 layout.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace geodesc {

// 3x3 CV_64F, normalised so that H(2,2) = 1. Throws Error naming the file.
cv::Mat ReadHomography(const std::string& path);
// The same from a file's text; `name` is used in errors.
cv::Mat ParseHomography(const std::string& text, const std::string& name);

// Projects (x, y) through H.
cv::Point2d ApplyHomography(const cv::Mat& H, double x, double y);

}  // namespace geodesc
