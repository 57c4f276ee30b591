#include "matching/pair_gate.h"

#include <cmath>

#include "util/error.h"

namespace geodesc {

void PairGateOptions::Check() const {
  verification.Check();
  geodesc::Check(verification.model == GeometryModel::kFundamental, "pair gate: needs a fundamental matrix");
  geodesc::Check(min_inliers >= 8, "pair gate: at least 8 inliers are needed for a fundamental matrix");
  geodesc::Check(std::isfinite(min_inlier_ratio) && min_inlier_ratio >= 0 && min_inlier_ratio <= 1,
                 "pair gate: the minimum inlier ratio must be in [0, 1]");
}

PairGateResult GatePair(const Keypoints& ka, const Keypoints& kb, const std::vector<Match>& putative,
                        const PairGateOptions& options) {
  options.Check();
  PairGateResult r;
  if (!options.enabled) {
    r.passed = true;
    return r;
  }
  if (static_cast<int>(putative.size()) < options.min_inliers) return r;
  VerificationResult v = VerifyMatches(ka, kb, putative, options.verification);
  if (v.model.empty()) return r;
  r.fundamental = v.model;
  r.num_inliers = v.num_inliers;
  r.passed = static_cast<int>(v.num_inliers) >= options.min_inliers &&
             static_cast<double>(v.num_inliers) >= options.min_inlier_ratio * static_cast<double>(putative.size());
  return r;
}

void PairVerificationOptions::Check() const {
  gate.Check();
  if (guided) {
    geodesc::Check(gate.enabled, "guided matching needs the pair gate, whose fundamental matrix gives its band: turn guided matching off too (--no-guided)");
    guided_matching.Check();
  }
}

PairVerificationOptions WithMatchingOf(PairVerificationOptions options, const MatchOptions& matching) {
  options.guided_matching.ratio = matching.ratio;
  options.guided_matching.mutual = matching.mutual;
  return options;
}

std::vector<Match> VerifiedPairMatches(const cv::Mat& a, const cv::Mat& b, const Keypoints& ka, const Keypoints& kb,
                                       std::vector<Match> putative, const PairVerificationOptions& options) {
  options.Check();
  const PairGateResult g = GatePair(ka, kb, putative, options.gate);
  if (!g.passed) return {};
  if (!options.guided) return putative;
  return MatchAlongEpipolarLines(a, b, ka, kb, g.fundamental, options.guided_matching);
}

}  // namespace geodesc
