#include "training/validation.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "evaluation/metrics.h"
#include "util/error.h"

namespace geodesc {

ValidationSet MakeValidationSet(const std::vector<SceneDataset>* scenes, int set_size, uint64_t seed,
                                int num_sets) {
  ValidationSet val;
  BatchSampler sampler(scenes, true);
  std::mt19937_64 rng(seed + 7919);
  val.sets = sampler.Geometric(num_sets, std::min(set_size, 64), rng);
  const int pairs = static_cast<int>(std::min<size_t>(4000, sampler.num_tracks()));
  Check(pairs >= 2, "validation needs at least two tracks in the validation scenes");
  val.positives = sampler.Random(pairs, rng);
  // Negatives pair each positive's first patch with the second patch of another
  // positive, along one random cycle through all of them: the tracks are
  // distinct, so no negative is secretly a match.
  std::vector<size_t> cycle(val.positives.size());
  std::iota(cycle.begin(), cycle.end(), size_t{0});
  std::shuffle(cycle.begin(), cycle.end(), rng);
  val.negatives.a = val.positives.a;
  val.negatives.b.resize(cycle.size());
  for (size_t k = 0; k < cycle.size(); ++k) val.negatives.b[cycle[k]] = val.positives.b[cycle[(k + 1) % cycle.size()]];
  return val;
}

namespace {

std::vector<float> Distances(const cv::Mat& a, const cv::Mat& b) {
  std::vector<float> d(static_cast<size_t>(a.rows));
  for (int i = 0; i < a.rows; ++i) d[static_cast<size_t>(i)] = static_cast<float>(cv::norm(a.row(i), b.row(i)));
  return d;
}

cv::Mat DescribeChecked(const PatchDescriptorFn& describe, const std::vector<PatchRef>& refs) {
  cv::Mat d = describe(refs);
  Check(d.type() == CV_32F && d.rows == static_cast<int>(refs.size()),
        "validation: the descriptor function returned the wrong shape");
  return d;
}

}  // namespace

ValidationMetrics Validate(const ValidationSet& set, const PatchDescriptorFn& describe,
                           ValidationDistances* distances) {
  ValidationMetrics m;
  const int n = set.sets.set_size;
  const cv::Mat sa = DescribeChecked(describe, set.sets.a), sb = DescribeChecked(describe, set.sets.b);
  int hits = 0;
  std::vector<float> within;  // every non-matching pairing inside a match set
  for (int s = 0; s < set.sets.num_sets; ++s) {
    cv::Mat sim = sa.rowRange(s * n, (s + 1) * n) * sb.rowRange(s * n, (s + 1) * n).t();
    for (int i = 0; i < n; ++i) {
      cv::Point best;
      cv::minMaxLoc(sim.row(i), nullptr, nullptr, nullptr, &best);
      hits += best.x == i;
      for (int j = 0; j < n; ++j)
        if (j != i) within.push_back(std::sqrt(std::max(0.0f, 2.0f - 2.0f * sim.at<float>(i, j))));
    }
  }
  m.matchset_accuracy = set.sets.size() ? static_cast<double>(hits) / static_cast<double>(set.sets.size()) : 0;

  const std::vector<float> pos = Distances(DescribeChecked(describe, set.positives.a),
                                           DescribeChecked(describe, set.positives.b));
  const std::vector<float> neg = Distances(DescribeChecked(describe, set.negatives.a),
                                           DescribeChecked(describe, set.negatives.b));
  m.positives = static_cast<int>(pos.size());
  m.negatives = static_cast<int>(neg.size());
  m.fpr95 = Fpr95(pos, neg);

  const std::vector<float> set_d = Distances(sa, sb);
  std::vector<float> similar;
  for (size_t i = 0; i < set_d.size(); ++i)
    if (set.sets.s_patch[i] >= 0.5f) similar.push_back(set_d[i]);
  m.similar_positives = static_cast<int>(similar.size());
  m.fpr95_similar = Fpr95(similar, neg);
  m.matchset_negatives = static_cast<int>(within.size());
  m.fpr95_matchset = Fpr95(set_d, within);

  std::vector<float> scores;
  std::vector<int> labels;
  // Negatives first: ties rank against the descriptor.
  for (float d : neg) { scores.push_back(-d); labels.push_back(0); }
  for (float d : pos) { scores.push_back(-d); labels.push_back(1); }
  m.average_precision = AveragePrecision(scores, labels);

  if (!neg.empty()) {
    std::vector<float> sorted = neg;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const float median = sorted[sorted.size() / 2];
    m.far_positives = pos.empty() ? 1.0
                                  : static_cast<double>(std::count_if(pos.begin(), pos.end(),
                                                                      [&](float d) { return d > median; })) /
                                        static_cast<double>(pos.size());
  }
  if (distances) *distances = {pos, similar, neg, within};
  return m;
}

nlohmann::json ValidationMetrics::ToJson() const {
  return {{"fpr95", fpr95},
          {"matchset_accuracy", matchset_accuracy},
          {"fpr95_similar", fpr95_similar},
          {"fpr95_matchset", fpr95_matchset},
          {"average_precision", average_precision},
          {"far_positives", far_positives},
          {"positives", positives},
          {"similar_positives", similar_positives},
          {"negatives", negatives},
          {"matchset_negatives", matchset_negatives}};
}

}  // namespace geodesc
