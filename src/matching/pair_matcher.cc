#include "matching/pair_matcher.h"

#include <cmath>
#include <cstdio>

#include "util/error.h"

namespace geodesc {

float DefaultRatio(DescriptorKind kind, float model_ratio) {
  if (kind != DescriptorKind::kGeoDesc) return 0.8f;
  return model_ratio > 0 && model_ratio < 1 ? model_ratio : kFallbackGeoDescRatio;
}

void RatioTestOptions::Check() const {
  if (!threshold) return;
  geodesc::Check(!off, "--ratio, --no-ratio: give one of them");
  const float r = *threshold;
  char got[32];
  std::snprintf(got, sizeof got, "%g", r);
  geodesc::Check(r > 0 && r < 1, std::string("--ratio: must be in (0, 1), got ") + got +
                                     " (--no-ratio, ratio=False in Python, switches the test off)");
}

float RatioTestOptions::Resolve(float own) const {
  Check();
  if (off) return 0;
  return threshold ? *threshold : own;
}

std::vector<Match> PairMatchResult::Inliers() const {
  std::vector<Match> out;
  for (size_t i = 0; i < putative.size(); ++i)
    if (i < verification.inlier.size() && verification.inlier[i]) out.push_back(putative[i]);
  return out;
}

void CheckComparable(const FeatureSet& a, const FeatureSet& b, const std::string& name_a,
                     const std::string& name_b) {
  Check(a.kind == b.kind, name_a + " holds " + DescriptorKindName(a.kind) + " descriptors but " + name_b +
                              " holds " + DescriptorKindName(b.kind));
  Check(a.model_id == b.model_id, name_a + " and " + name_b + " were made by different models (" +
                                      a.model_id + " vs " + b.model_id + ")");
  Check(a.description == b.description, name_a + " and " + name_b + " were described differently (" +
                                            a.description.Name() + " vs " + b.description.Name() +
                                            "); extract both with the same --domain-pooling and --frames");
  Check(a.descriptors.empty() || b.descriptors.empty() || a.descriptors.cols == b.descriptors.cols,
        name_a + " and " + name_b + " have different descriptor dimensions");
}

PairMatchResult MatchFeatureSets(const FeatureSet& a, const FeatureSet& b, const PairMatchOptions& options) {
  PairMatchResult result;
  result.putative = MatchDescriptors(FloatDescriptors(a), FloatDescriptors(b), options.matching);
  result.verification.inlier.assign(result.putative.size(), false);
  if (options.verify) result.verification = VerifyMatches(a.keypoints, b.keypoints, result.putative, options.verification);
  return result;
}

nlohmann::json PairMatchToJson(const FeatureSet& a, const FeatureSet& b, const PairMatchResult& result) {
  // The keypoints' coordinates come after the four columns older readers
  // index, to 1/1000 pixel (a float's full digits help nobody reading them).
  auto px = [](float v) { return std::round(static_cast<double>(v) * 1000.0) / 1000.0; };
  nlohmann::json matches = nlohmann::json::array();
  for (size_t i = 0; i < result.putative.size(); ++i) {
    const Match& m = result.putative[i];
    const Keypoint &ka = a.keypoints[m.a], &kb = b.keypoints[m.b];
    matches.push_back({m.a, m.b, m.distance, static_cast<bool>(result.verification.inlier[i]), px(ka.x), px(ka.y),
                       px(kb.x), px(kb.y)});
  }
  return {{"keypoints_a", a.size()},
          {"keypoints_b", b.size()},
          {"descriptor", DescriptorKindName(a.kind)},
          {"model_id", a.model_id},
          {"putative", result.num_putative()},
          {"inliers", result.num_inliers()},
          {"match_columns", {"a", "b", "distance", "inlier", "xa", "ya", "xb", "yb"}},
          {"matches", matches}};
}

}  // namespace geodesc
