#include "evaluation/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace geodesc {

double Fpr95(std::vector<float> positive, const std::vector<float>& negative) {
  if (positive.empty() || negative.empty()) return 1.0;
  std::sort(positive.begin(), positive.end());
  size_t k = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(positive.size()))) - 1;
  float threshold = positive[std::min(k, positive.size() - 1)];
  size_t false_positives = 0;
  for (float d : negative) false_positives += d <= threshold;
  return static_cast<double>(false_positives) / static_cast<double>(negative.size());
}

double AveragePrecision(const std::vector<float>& scores, const std::vector<int>& labels, int num_positives) {
  std::vector<size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  int total = num_positives;
  if (total <= 0) for (int l : labels) total += l != 0;
  if (total == 0) return 0.0;
  double ap = 0;
  int hits = 0;
  for (size_t rank = 0; rank < order.size(); ++rank) {
    if (labels[order[rank]]) {
      ++hits;
      ap += static_cast<double>(hits) / static_cast<double>(rank + 1);
    }
  }
  return ap / total;
}

namespace {

// Stable ranking by descending score, dropping -inf scores (never retrieved).
std::vector<size_t> RankByScore(const std::vector<float>& scores) {
  std::vector<size_t> order;
  order.reserve(scores.size());
  for (size_t i = 0; i < scores.size(); ++i)
    if (scores[i] > -std::numeric_limits<float>::infinity()) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  return order;
}

}  // namespace

double TrapezoidalAveragePrecisionFromRanks(const std::vector<size_t>& ranks, size_t num_positives) {
  if (num_positives == 0) return 0.0;
  // Recall only moves at a positive, by 1/P; the trapezoid there spans the
  // precision just before it (1 at rank 0, as numpy's 1e-10 / 1e-10) and after it.
  constexpr double kSmall = 1e-10;
  double area = 0;
  for (size_t j = 0; j < ranks.size(); ++j) {
    double r = static_cast<double>(ranks[j]);
    double before = ranks[j] == 0 ? 1.0 : std::max(static_cast<double>(j), kSmall) / r;
    double after = static_cast<double>(j + 1) / (r + 1);
    area += 0.5 * (before + after);
  }
  return area / static_cast<double>(num_positives);
}

double TrapezoidalAveragePrecision(const std::vector<float>& scores, const std::vector<int>& labels,
                                   size_t num_positives) {
  std::vector<size_t> order = RankByScore(scores);
  size_t labelled = 0;
  for (int l : labels) labelled += l != 0;
  std::vector<size_t> ranks;
  for (size_t r = 0; r < order.size(); ++r)
    if (labels[order[r]]) ranks.push_back(r);
  return TrapezoidalAveragePrecisionFromRanks(ranks, std::max(num_positives, labelled));
}

double RocAuc(const std::vector<float>& scores, const std::vector<int>& labels) {
  std::vector<size_t> order = RankByScore(scores);
  size_t p = 0;
  for (int l : labels) p += l != 0;
  size_t n = labels.size() - p;
  if (p == 0 || n == 0) return 0.0;
  // Each negative adds a trapezoid of width 1/n at the current tpr (no two
  // points move both axes at once, as in numpy's cumulative tp/fp).
  double area = 0;
  size_t tp = 0;
  for (size_t i : order) {
    if (labels[i]) ++tp;
    else area += static_cast<double>(tp) / static_cast<double>(p);
  }
  return area / static_cast<double>(n);
}

}  // namespace geodesc
