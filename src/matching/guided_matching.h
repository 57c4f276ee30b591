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
  // The fundamental matrix: USAC on the unconstrained matches, kept only
  // with at least this many inliers (otherwise the pair keeps those matches).
  // Classic RANSAC's 7-point F put 18 % of Herzjesu 1-6's true matches more
  // than 4 px from its lines, USAC's none (docs/results/reconstruction/CONCLUSION.md).
  VerificationOptions verification = {GeometryModel::kFundamental, RansacMethod::kUsacAccurate};
  int min_inliers = 15;
  // ... and at least this share of the putative matches. Below it the
  // fundamental matrix rests on a few matches, often in one corner of the
  // image; its band elsewhere admits wrong matches that the same geometry then
  // "verifies" (Herzjesu's widest pairs: 92 % of guided matches off the true
  // epipolar lines). 0.25 is COLMAP's SiftMatching.min_inlier_ratio, the
  // smallest ratio its own RANSAC is sized for. 0 guides every pair.
  double min_inlier_ratio = 0.25;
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
