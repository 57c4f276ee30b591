// Guided matching (COLMAP's SiftMatching.guided_matching, Hartley & Zisserman
// §11.9): once a pair's fundamental matrix is known, match again among the
// candidates that lie within a few pixels of each other's epipolar lines. The
// band removes most of the look-alikes that made the ratio test reject a true
// match in the unconstrained search, so a pair gains matches, and tracks gain
// observations, without admitting matches that contradict the geometry.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "features/keypoint.h"
#include "matching/geometric_verification.h"
#include "matching/matcher.h"

namespace geodesc {

struct GuidedMatchOptions {
  // Symmetric point-to-epipolar-line distance, pixels (COLMAP's max_error is 4).
  double max_epipolar_error_px = 4.0;
  // Ratio test and mutual check among the candidates inside the band.
  float ratio = 0.89f;
  bool mutual = true;
  // The fundamental matrix: RANSAC on the unconstrained matches, kept only
  // with at least this many inliers and this share of the matches as inliers
  // (otherwise the pair keeps those matches).
  // Classic RANSAC's F is its best 7-point sample's; USAC's (RansacMethod::
  // kUsacAccurate) is refitted to its inliers and far more accurate away from
  // them. A weak F's band admits wrong matches that the same geometry then
  // "verifies". Gating at COLMAP's min_inlier_ratio (0.25) and USAC halve the
  // verified matches off the true epipolar lines on the Strecha scenes, but
  // gave fewer points on the selection scene and no better cameras, so the
  // defaults are the reconstruction study's best row: classic RANSAC, no gate
  // (docs/results/reconstruction/CONCLUSION.md).
  VerificationOptions verification;
  int min_inliers = 15;
  double min_inlier_ratio = 0;
  void Check() const;
};

// Matches of descriptor rows a (N x D, CV_32F) and b (M x D) whose keypoints
// satisfy x_b^T F x_a ~ 0 within the band; F is 3x3 CV_64F in the keypoints'
// pixel frame.
std::vector<Match> MatchAlongEpipolarLines(const cv::Mat& a, const cv::Mat& b, const Keypoints& ka,
                                           const Keypoints& kb, const cv::Mat& fundamental,
                                           const GuidedMatchOptions& options);

// `putative`: the pair's unconstrained matches. Estimates F from them and
// returns the guided matches, or `putative` itself where F is not found with
// options.min_inliers inliers and options.min_inlier_ratio of the putative matches.
std::vector<Match> GuidedMatch(const cv::Mat& a, const cv::Mat& b, const Keypoints& ka, const Keypoints& kb,
                               const std::vector<Match>& putative, const GuidedMatchOptions& options);

}  // namespace geodesc
