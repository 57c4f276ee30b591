// Random descriptor sets for matching tests: rows drawn from a unit Gaussian
// and normalised, so distances have no ties.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

namespace geodesc::testing {

inline cv::Mat RandomUnitRows(int n, int d, uint64_t seed) {
  cv::Mat m(n, d, CV_32F);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::NORMAL, 0, 1);
  for (int i = 0; i < n; ++i) m.row(i) /= cv::norm(m.row(i));
  return m;
}

}  // namespace geodesc::testing
