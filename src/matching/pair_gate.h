// The pair gate: an image pair contributes matches only if its own putative
// matches pass a robust two-view test, a fundamental matrix by MAGSAC++ with
// at least 25 inliers and a quarter of the matches as inliers (COLMAP's
// floor is 15 and 0.25). Chance alone gives two unrelated photos 15-23
// inliers among 50-250 ratio-test matches, and COLMAP's verification accepts
// them (with guided matching, matches that agree with a chance F by
// construction). On a folder of two training scenes and five distractors
// (scripts/messy_folder_benchmark.sh), 24 of its 241 cross-scene pairs pass
// at 15 inliers and 0.25, none at 25 (no cross pair has more than 23), and
// 104 of the 110 same-scene pairs pass (108 at 15). A pair that passes is
// guided in the band of the gate's own F.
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
  int min_inliers = 25;           // COLMAP's SiftMatching.min_num_inliers is 15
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
