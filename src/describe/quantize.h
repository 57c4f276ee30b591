// uint8 descriptors (paper §5.3, reference §1): q = saturate(f * 128 + 128),
// mapping [-1, 1] to [0, 255]; a component of exactly 1.0 saturates to 255
// instead of wrapping to 0.
#pragma once

#include <opencv2/core.hpp>

namespace geodesc {

cv::Mat QuantizeDescriptors(const cv::Mat& float_descriptors);  // CV_32F -> CV_8U

}  // namespace geodesc
