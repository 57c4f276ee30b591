#include "describe/domain_pooling.h"

#include <cmath>

#include "util/error.h"

namespace geodesc {

void DomainPoolingOptions::Check() const {
  geodesc::Check(sizes >= 1 && sizes <= 9, "--domain-pooling must be in [1, 9] window sizes (1: off)");
  geodesc::Check(step_log2 > 0 && step_log2 <= 1, "--pooling-step must be in (0, 1] (log2 of the sigma ratio)");
}

std::vector<double> DomainPoolingOptions::Factors() const {
  std::vector<double> factors;
  for (int i = 0; i < sizes; ++i) factors.push_back(std::exp2((i - 0.5 * (sizes - 1)) * step_log2));
  return factors;
}

Keypoints PoolingKeypoints(const Keypoints& keypoints, const DomainPoolingOptions& options) {
  const std::vector<double> factors = options.Factors();
  Keypoints out;
  out.reserve(keypoints.size() * factors.size());
  for (const Keypoint& k : keypoints) {
    for (double f : factors) {
      Keypoint scaled = k;
      scaled.scale = static_cast<float>(k.scale * f);
      out.push_back(scaled);
    }
  }
  return out;
}

cv::Mat PoolDescriptorRows(const float* rows, size_t count, int sizes, int dim) {
  cv::Mat pooled(static_cast<int>(count), dim, CV_32F, cv::Scalar(0));
  for (size_t k = 0; k < count; ++k) {
    float* out = pooled.ptr<float>(static_cast<int>(k));
    for (int s = 0; s < sizes; ++s) {
      const float* row = rows + (k * sizes + s) * dim;
      for (int d = 0; d < dim; ++d) out[d] += row[d];
    }
    double norm = 0;
    for (int d = 0; d < dim; ++d) norm += double(out[d]) * out[d];
    if (norm > 0) {
      const float inv = static_cast<float>(1 / std::sqrt(norm));
      for (int d = 0; d < dim; ++d) out[d] *= inv;
    }
  }
  return pooled;
}

}  // namespace geodesc
