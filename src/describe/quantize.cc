#include "describe/quantize.h"

#include <algorithm>
#include <cmath>

#include "util/error.h"

namespace geodesc {

cv::Mat QuantizeDescriptors(const cv::Mat& f) {
  Check(f.empty() || f.type() == CV_32F, "quantisation needs float32 descriptors");
  cv::Mat q(f.rows, f.cols, CV_8U);
  for (int i = 0; i < f.rows; ++i) {
    const float* src = f.ptr<float>(i);
    uint8_t* dst = q.ptr<uint8_t>(i);
    for (int j = 0; j < f.cols; ++j) {
      // Truncation as the reference's cast, but saturated.
      float v = std::floor(src[j] * 128.0f + 128.0f);
      dst[j] = static_cast<uint8_t>(std::min(255.0f, std::max(0.0f, v)));
    }
  }
  return q;
}

}  // namespace geodesc
