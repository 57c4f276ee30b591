// The ratio criterion for a learned descriptor (paper §5.1): precision =
// #correct / #putative nearest-neighbour matches that pass the ratio test
// d1 <= r d2, as a function of r; the ratio for a new descriptor is the one
// whose precision equals SIFT's at Lowe's 0.8, so that pipelines tuned for
// SIFT keep behaving the same.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "features/feature_set.h"

namespace geodesc {

struct RatioSample {
  float ratio;   // d1 / d2 (L2 distances) of a keypoint's nearest and second-nearest neighbour
  bool correct;  // the nearest neighbour is a true match
};

// One sample per keypoint of `a` that has a ground truth (`correct(i, j)`
// returns nothing for keypoints the ground truth cannot judge, e.g. outside
// the other image): nearest neighbour j of a's descriptor i among b's.
using MatchJudge = std::function<int(size_t a_index, size_t b_index)>;  // 1 correct, 0 wrong, -1 unknown
std::vector<RatioSample> CollectRatioSamples(const FeatureSet& a, const FeatureSet& b, const MatchJudge& judge);

struct PrecisionPoint {
  double ratio = 0, precision = 0;
  size_t putative = 0, correct = 0;
};

// Precision at each threshold of `ratios` (ascending), over all samples.
std::vector<PrecisionPoint> PrecisionCurve(const std::vector<RatioSample>& samples, const std::vector<double>& ratios);

// The threshold at which the curve's precision falls to `target` (linear
// interpolation between grid points; the curve's end if it never does).
double RatioForPrecision(const std::vector<PrecisionPoint>& curve, double target);

// The threshold grid used by the benchmark: 0.50, 0.51, ..., 1.00.
std::vector<double> DefaultRatioGrid();

nlohmann::json ToJson(const std::vector<PrecisionPoint>& curve);

}  // namespace geodesc
