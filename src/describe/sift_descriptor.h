// The hand-crafted baselines on the same keypoints: OpenCV SIFT descriptors and
// RootSIFT (Arandjelovic & Zisserman 2012: L1-normalise, square root), both
// returned with unit L2 norm so the same matcher serves all descriptors.
#pragma once

#include <opencv2/core.hpp>

#include "features/keypoint.h"

namespace geodesc {

// N x 128 CV_32F, unit rows, one per keypoint, in order.
cv::Mat ComputeSiftDescriptors(const cv::Mat& gray, const Keypoints& keypoints, bool root);

// One raw OpenCV SIFT row (1 x 128 CV_32F) into `dst` (1 x 128 CV_32F, left as
// it is for an all-zero row): SIFT L2-normalised, or RootSIFT; unit norm either way.
void NormalizeSiftRow(const cv::Mat& raw, bool root, cv::Mat dst);

}  // namespace geodesc
