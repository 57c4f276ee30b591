// Matching two images' features end to end: compatibility check, mutual NN +
// ratio matching, geometric verification.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>

#include "features/feature_set.h"
#include "matching/geometric_verification.h"
#include "matching/matcher.h"

namespace geodesc {

// The ratio each descriptor is used with: for GeoDesc the model's own
// calibrated ratio (`model_ratio`, FeatureSet::model_ratio / the card's
// matching_ratio) where it has one, else 0.89 (paper §5.1: the ratio that gives
// the paper's model the precision SIFT has at Lowe's 0.8); 0.8 for the others.
constexpr float kFallbackGeoDescRatio = 0.89f;
float DefaultRatio(DescriptorKind kind, float model_ratio = 0);
inline float DefaultRatio(const FeatureSet& features) { return DefaultRatio(features.kind, features.model_ratio); }

// The ratio test a user asks for, one rule for every command and for Python:
// nothing given, the descriptor's own ratio (DefaultRatio, or what the caller
// passes to Resolve); `off` (--no-ratio, ratio=False), no ratio test; or a
// threshold in (0, 1). A threshold of 0, below 0, 1 or more, or non-finite is
// an error, never another way of saying "off" or "the default".
struct RatioTestOptions {
  std::optional<float> threshold;
  bool off = false;
  void Check() const;
  // MatchOptions::ratio: the threshold, 0 when off, else `own`. Checks first.
  float Resolve(float own) const;
};

struct PairMatchOptions {
  MatchOptions matching;
  VerificationOptions verification;
  bool verify = true;
};

struct PairMatchResult {
  std::vector<Match> putative;
  VerificationResult verification;
  size_t num_putative() const { return putative.size(); }
  size_t num_inliers() const { return verification.num_inliers; }
  std::vector<Match> Inliers() const;
};

// Throws Error if the two sets cannot be compared (different descriptor kinds,
// models or dimensions).
void CheckComparable(const FeatureSet& a, const FeatureSet& b, const std::string& name_a,
                     const std::string& name_b);

PairMatchResult MatchFeatureSets(const FeatureSet& a, const FeatureSet& b, const PairMatchOptions& options);

// {"keypoints_a", "keypoints_b", "putative", "inliers", "match_columns",
//  "matches": [[a, b, d, inlier, xa, ya, xb, yb], ...]} (docs/FILE_FORMATS.md)
nlohmann::json PairMatchToJson(const FeatureSet& a, const FeatureSet& b, const PairMatchResult& result);

}  // namespace geodesc
