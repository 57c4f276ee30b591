// Deterministic synthetic images for tests that must run without real data.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace geodesc::testing {

// A textured 8-bit image: multi-scale smoothed noise plus random discs and
// bars, rich in SIFT keypoints. Same seed, same image.
cv::Mat TexturedImage(int width, int height, uint64_t seed);

// A fresh empty directory under the system temp dir, removed by the caller.
std::string MakeTempDir(const std::string& prefix);

}  // namespace geodesc::testing
