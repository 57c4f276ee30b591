// Domain-size pooling of a patch descriptor (Dong & Soatto, CVPR 2015, who
// pool SIFT's histograms: describe/dsp_sift.h), for the learned descriptors:
// each keypoint is described on `sizes` windows whose sigmas are spaced
// 2^step_log2 apart around the detected one, and the mean of the descriptors
// is renormalised. Why: the detector's scale is off by more than the training
// jitter for a third of the true partners on Oxford (scripts/frame_oracle.py:
// 36.5 % beyond 2^0.25), and a pooled descriptor varies less with that error.
// The cost is `sizes` times the network's work.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "features/keypoint.h"

namespace geodesc {

struct DomainPoolingOptions {
  int sizes = 1;            // 1: off (the detected window only)
  // The windows' sigma ratio, log2: the scale error beyond which the frame oracle
  // counts a partner as off (held-out warps cannot tell it from 0.125:
  // docs/results/pooling/CONCLUSION.md).
  double step_log2 = 0.25;
  void Check() const;
  // The sigma factors, ascending, symmetric about 1 in log scale.
  std::vector<double> Factors() const;
};

// Each keypoint repeated once per factor (its scale times the factor), keypoint
// by keypoint: rows k * sizes .. k * sizes + sizes - 1 belong to keypoint k.
Keypoints PoolingKeypoints(const Keypoints& keypoints, const DomainPoolingOptions& options);

// `rows`: count * sizes rows of `dim` floats in PoolingKeypoints' order.
// Returns count x dim CV_32F: each keypoint's mean row, unit norm (zero where
// the mean is zero).
cv::Mat PoolDescriptorRows(const float* rows, size_t count, int sizes, int dim);

}  // namespace geodesc
