// Geometric verification of putative matches with OpenCV RANSAC: a fundamental
// matrix (general scenes) or a homography (planar scenes, Oxford pairs).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "features/keypoint.h"
#include "matching/matcher.h"

namespace geodesc {

enum class GeometryModel { kFundamental, kHomography };
GeometryModel ParseGeometryModel(const std::string& name);  // "fundamental" | "homography"

// kRansac: OpenCV's classic RANSAC (the reference demo's); its fundamental
// matrix is the best 7-point sample's, exact on 7 points and only within the
// threshold on the others. kUsacAccurate: OpenCV's USAC (graph-cut RANSAC with
// local optimisation, the model refitted to its inliers): a far more accurate
// F, which guided matching needs (its band is the F's epipolar lines).
// kMagsac: OpenCV's MAGSAC++ (USAC_MAGSAC: inliers weighted over a range of
// noise scales up to the threshold, so no single threshold decides them), the
// estimator of the pair gate (matching/pair_gate.h).
enum class RansacMethod { kRansac, kUsacAccurate, kMagsac };
// "ransac" | "usac" | "magsac"
RansacMethod ParseRansacMethod(const std::string& name);

struct VerificationOptions {
  GeometryModel model = GeometryModel::kFundamental;
  RansacMethod method = RansacMethod::kRansac;
  double threshold_px = 4.0;  // reference demo: 4 px, confidence 0.999
  double confidence = 0.999;
  int max_iterations = 10000;
  void Check() const;
};

struct VerificationResult {
  cv::Mat model;                // 3x3 CV_64F, empty when estimation failed
  std::vector<bool> inlier;     // one flag per input match
  size_t num_inliers = 0;
};

VerificationResult VerifyMatches(const Keypoints& a, const Keypoints& b,
                                 const std::vector<Match>& matches, const VerificationOptions& options);

}  // namespace geodesc
