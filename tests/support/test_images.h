// Deterministic synthetic images for tests that must run without real data.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace geodesc::testing {

// A textured 8-bit image: multi-scale smoothed noise plus random discs and
// bars, rich in SIFT keypoints. Same seed, same image.
cv::Mat TexturedImage(int width, int height, uint64_t seed);

// An Oxford-style sequence in `dir`: img1.png (TexturedImage) and img2..img6.png,
// img1 rotated by `degrees_step` * k and scaled by 1 - `scale_step` * k about its
// centre (k = 1..5), with the homographies H1to<k+1>p.xml (OpenCV XML).
void WriteHomographySequence(const std::string& dir, int width, int height, uint64_t seed,
                             double degrees_step = 3.0, double scale_step = 0.03);

// `image` as a baseline JPEG whose frame header (SOF0) claims width x height
// pixels instead: a small file that decoders would try to make huge.
std::vector<uint8_t> JpegClaimingSize(const cv::Mat& image, int width, int height);

// A fresh empty directory under the system temp dir, removed by the caller.
std::string MakeTempDir(const std::string& prefix);

}  // namespace geodesc::testing
