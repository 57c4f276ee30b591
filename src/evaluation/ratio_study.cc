#include "evaluation/ratio_study.h"

#include <algorithm>
#include <cmath>

#include "matching/matcher.h"
#include "util/error.h"

namespace geodesc {

std::vector<RatioSample> CollectRatioSamples(const FeatureSet& a, const FeatureSet& b, const MatchJudge& judge) {
  std::vector<RatioSample> samples;
  if (a.size() == 0 || b.size() < 2) return samples;
  const NeighbourTable t = TwoNearestNeighbours(FloatDescriptors(a), FloatDescriptors(b));
  for (size_t i = 0; i < a.size(); ++i) {
    const int verdict = judge(i, static_cast<size_t>(t.a_nn1[i]));
    if (verdict < 0) continue;
    // The table holds squared distances.
    const float d1 = std::sqrt(std::max(0.0f, t.a_d1[i])), d2 = std::sqrt(std::max(0.0f, t.a_d2[i]));
    samples.push_back({d2 > 0 ? d1 / d2 : 1.0f, verdict == 1});
  }
  return samples;
}

std::vector<PrecisionPoint> PrecisionCurve(const std::vector<RatioSample>& samples, const std::vector<double>& ratios) {
  Check(std::is_sorted(ratios.begin(), ratios.end()), "ratio thresholds must be ascending");
  std::vector<RatioSample> sorted = samples;
  std::sort(sorted.begin(), sorted.end(), [](const RatioSample& x, const RatioSample& y) { return x.ratio < y.ratio; });
  std::vector<PrecisionPoint> curve;
  size_t k = 0, correct = 0;
  for (double r : ratios) {
    while (k < sorted.size() && sorted[k].ratio <= r) correct += sorted[k++].correct;
    PrecisionPoint p;
    p.ratio = r;
    p.putative = k;
    p.correct = correct;
    p.precision = k ? static_cast<double>(correct) / k : 1.0;
    curve.push_back(p);
  }
  return curve;
}

double RatioForPrecision(const std::vector<PrecisionPoint>& curve, double target) {
  Check(!curve.empty(), "empty precision curve");
  for (size_t i = 1; i < curve.size(); ++i) {
    const PrecisionPoint &p = curve[i - 1], &q = curve[i];
    if (p.precision >= target && q.precision <= target) {
      if (p.precision == q.precision) return p.ratio;
      return p.ratio + (q.ratio - p.ratio) * (p.precision - target) / (p.precision - q.precision);
    }
  }
  return curve.front().precision < target ? curve.front().ratio : curve.back().ratio;
}

std::vector<double> DefaultRatioGrid() {
  std::vector<double> grid;
  for (int i = 50; i <= 100; ++i) grid.push_back(i / 100.0);
  return grid;
}

nlohmann::json ToJson(const std::vector<PrecisionPoint>& curve) {
  nlohmann::json j = nlohmann::json::array();
  for (const PrecisionPoint& p : curve)
    j.push_back({{"ratio", p.ratio}, {"precision", p.precision}, {"putative", p.putative}, {"correct", p.correct}});
  return j;
}

}  // namespace geodesc
