// Guided matching (COLMAP's SiftMatching.guided_matching, Hartley & Zisserman
// §11.9): once a pair's fundamental matrix is known (the pair gate's,
// matching/pair_gate.h), match again among the
// candidates that lie within a few pixels of each other's epipolar lines. The
// band removes most of the look-alikes that made the ratio test reject a true
// match in the unconstrained search, so a pair gains matches, and tracks gain
// observations, without admitting matches that contradict the geometry.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "features/keypoint.h"
#include "matching/matcher.h"

namespace geodesc {

struct GuidedMatchOptions {
  // Symmetric point-to-epipolar-line distance, pixels (COLMAP's max_error is 4).
  double max_epipolar_error_px = 4.0;
  // Ratio test and mutual check among the candidates inside the band.
  float ratio = 0.89f;
  bool mutual = true;
  void Check() const;
};

// Matches of descriptor rows a (N x D, CV_32F) and b (M x D) whose keypoints
// satisfy x_b^T F x_a ~ 0 within the band; F is 3x3 CV_64F in the keypoints'
// pixel frame.
std::vector<Match> MatchAlongEpipolarLines(const cv::Mat& a, const cv::Mat& b, const Keypoints& ka,
                                           const Keypoints& kb, const cv::Mat& fundamental,
                                           const GuidedMatchOptions& options);

}  // namespace geodesc
