// The pair gate: an image pair contributes matches only if its own putative
// matches pass a robust two-view test, a fundamental matrix by MAGSAC++ with
// at least COLMAP's 15 inliers and a quarter of the matches as inliers.
// Chance alone gives two unrelated photos 15 RANSAC inliers among a few
// hundred ratio-test matches, and a fundamental matrix fitted to them would
// let guided matching collect matches that agree with it by construction
// (which COLMAP's verification then accepts); the inlier ratio is what chance
// does not reach. A pair that passes is guided in the band of the gate's own F.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "features/keypoint.h"
#include "matching/geometric_verification.h"
#include "matching/guided_matching.h"
#include "matching/matcher.h"

namespace geodesc {

struct PairGateOptions {
  bool enabled = true;  // off: every pair keeps its putative matches (COLMAP's verification alone decides)
  // The estimator: MAGSAC++ (OpenCV's USAC_MAGSAC), F, COLMAP's 4 px.
  VerificationOptions verification = {GeometryModel::kFundamental, RansacMethod::kMagsac, 4.0, 0.999, 10000};
  int min_inliers = 15;           // COLMAP's SiftMatching.min_num_inliers
  double min_inlier_ratio = 0.25;  // COLMAP's SiftMatching.min_inlier_ratio
  void Check() const;
};

struct PairGateResult {
  bool passed = false;
  cv::Mat fundamental;  // 3x3 CV_64F where estimated
  size_t num_inliers = 0;
};

// The gate's test of a pair's putative matches (a disabled gate passes every pair, without an F).
PairGateResult GatePair(const Keypoints& ka, const Keypoints& kb, const std::vector<Match>& putative,
                        const PairGateOptions& options);

// How a pair's matches are verified before they are written.
struct PairVerificationOptions {
  PairGateOptions gate;
  // Guided matching in the band of the gate's F (needs the gate); its ratio
  // and mutual check are set by the caller from the unconstrained matching's.
  bool guided = false;
  GuidedMatchOptions guided_matching;
  void Check() const;
};

// `options` with the guided ratio and mutual check of the unconstrained matching.
PairVerificationOptions WithMatchingOf(PairVerificationOptions options, const MatchOptions& matching);

// The matches a pair contributes: none where `putative` fails the gate, the
// guided matches where it passes and `options.guided`, else `putative`.
// a, b: the descriptor rows (CV_32F) of ka, kb.
std::vector<Match> VerifiedPairMatches(const cv::Mat& a, const cv::Mat& b, const Keypoints& ka, const Keypoints& kb,
                                       std::vector<Match> putative, const PairVerificationOptions& options);

}  // namespace geodesc
