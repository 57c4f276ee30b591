#include "evaluation/metrics.h"

#include <algorithm>
#include <cmath>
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

}  // namespace geodesc
