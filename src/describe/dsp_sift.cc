#include "describe/dsp_sift.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>

#include "describe/sift_descriptor.h"
#include "features/sift_detector.h"
#include "util/error.h"

namespace geodesc {

void DspSiftOptions::Check() const {
  geodesc::Check(std::isfinite(min_scale) && std::isfinite(max_scale) && min_scale > 0 && min_scale <= max_scale &&
                     max_scale <= 16,
                 "DSP-SIFT: scales must satisfy 0 < min <= max <= 16");
  geodesc::Check(num_scales >= 1 && num_scales <= 64, "DSP-SIFT: the number of scales must be in [1, 64]");
}

std::vector<double> DspSiftOptions::Scales() const {
  Check();
  std::vector<double> s;
  const double step = (max_scale - min_scale) / num_scales;
  for (int i = 0; i < num_scales; ++i) s.push_back(min_scale + i * step);
  return s;
}

namespace {

// OpenCV 4.6's calcSIFTDescriptor sizes its raw-descriptor buffer by the
// window's pixel count, (2r + 1)^2 with r = round(10.6 * size / 2 on the
// keypoint's level), and writes 128 floats into it: a window under about
// 1.04 px on its level (r <= 5) overflows the heap. The smallest windows
// (window factors below 1 on small keypoints) are widened to this size on their
// level, with a margin; found by valgrind, and by glibc's malloc in the tests.
constexpr float kMinLevelSize = 1.25f;

// The keypoint's size on its own scale-space level (cv::SIFT's unpackOctave).
float LevelScale(const cv::KeyPoint& k) {
  int octave = k.octave & 255;
  if (octave >= 128) octave |= -128;
  return octave >= 0 ? 1.0f / static_cast<float>(1 << octave) : static_cast<float>(1 << -octave);
}

// Every keypoint at every window factor in one cv::SIFT::compute call (one
// scale space for all), then the mean over factors per keypoint, RootSIFT-normalised.
cv::Mat PooledDescriptors(const cv::Mat& image, const std::vector<cv::KeyPoint>& keypoints,
                          const std::vector<double>& scales) {
  const size_t n = keypoints.size(), m = scales.size();
  cv::Mat out(static_cast<int>(n), 128, CV_32F, cv::Scalar(0));
  if (n == 0) return out;
  std::vector<cv::KeyPoint> all;
  all.reserve(n * m);
  for (size_t i = 0; i < n; ++i) {
    for (size_t s = 0; s < m; ++s) {
      cv::KeyPoint k = keypoints[i];
      k.size = std::max(static_cast<float>(k.size * scales[s]), kMinLevelSize / LevelScale(k));
      k.class_id = static_cast<int>(i);  // put the descriptors back in place (compute may drop some)
      all.push_back(k);
    }
  }
  cv::Mat desc;
  cv::SIFT::create()->compute(image, all, desc);
  cv::Mat sum(static_cast<int>(n), 128, CV_32F, cv::Scalar(0));
  for (int r = 0; r < desc.rows; ++r) {
    const int i = all[static_cast<size_t>(r)].class_id;
    cv::Mat row = sum.row(i);
    row += desc.row(r);
  }
  // The mean and the sum differ by a factor that the normalisation removes.
  for (int i = 0; i < out.rows; ++i) NormalizeSiftRow(sum.row(i), true, out.row(i));
  return out;
}

}  // namespace

cv::Mat ComputeDspSiftDescriptors(const cv::Mat& gray, const Keypoints& keypoints, const DspSiftOptions& options) {
  Check(!gray.empty() && gray.type() == CV_8UC1, "DSP-SIFT needs an 8-bit grayscale image");
  std::vector<cv::KeyPoint> cv_kps;
  cv_kps.reserve(keypoints.size());
  for (const Keypoint& kp : keypoints) cv_kps.push_back(ToCvKeyPoint(kp));
  return PooledDescriptors(gray, cv_kps, options.Scales());
}

void DspSiftOfPatch(const cv::Mat& patch, float size, const DspSiftOptions& options, cv::Mat dst) {
  Check(!patch.empty() && patch.type() == CV_8UC1 && patch.rows == patch.cols, "DSP-SIFT: patches must be 8-bit squares");
  const float c = (patch.cols - 1) / 2.0f;
  std::vector<cv::KeyPoint> kp{cv::KeyPoint(c, c, size, 0.0f, 0.0f, 0)};
  PooledDescriptors(patch, kp, options.Scales()).copyTo(dst);
}

}  // namespace geodesc
