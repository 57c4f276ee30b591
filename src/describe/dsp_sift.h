// DSP-SIFT (Dong & Soatto, CVPR 2015): SIFT descriptors pooled over domain
// sizes. For each keypoint, OpenCV's SIFT descriptor is computed on the
// keypoint's own scale-space level with the descriptor window scaled by each
// factor of `scales` (the SIFT histograms of one point over a range of
// neighbourhood sizes), the per-size descriptors are averaged, and the mean is
// RootSIFT-normalised (L1, square root: unit L2 norm).
//
// The defaults are COLMAP 3.8's (SiftExtractionOptions: dsp_max_scale 3,
// dsp_num_scales 10) with its spacing, factor_s = min + s (max - min) / num for
// s = 0 .. num - 1, except the smallest factor: 0.25, not COLMAP's 1/6.
// The cause of the heap corruption first seen at 1/6 (OpenCV 4.6 sizes a
// buffer of 128 floats by the window's pixel count) was found later; windows
// under 1.25 px on their level are now widened to that (dsp_sift.cc), at any
// factor. 0.25 stays: the published figures were made with it.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "features/keypoint.h"

namespace geodesc {

struct DspSiftOptions {
  double min_scale = 0.25;
  double max_scale = 3.0;
  int num_scales = 10;
  void Check() const;
  // The window factors, ascending.
  std::vector<double> Scales() const;
};

// N x 128 CV_32F, unit rows, one per keypoint, in order (an all-zero row where
// OpenCV returned no descriptor at any size).
cv::Mat ComputeDspSiftDescriptors(const cv::Mat& gray, const Keypoints& keypoints, const DspSiftOptions& options = {});

// The same for one ready-cut patch (8-bit, square): one upright keypoint at
// its centre whose SIFT window (OpenCV KeyPoint::size) is `size`, on octave 0.
// Returns 1 x 128 CV_32F into `dst`.
void DspSiftOfPatch(const cv::Mat& patch, float size, const DspSiftOptions& options, cv::Mat dst);

}  // namespace geodesc
