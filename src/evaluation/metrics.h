// Descriptor metrics shared by validation and the benchmarks.
#pragma once

#include <vector>

namespace geodesc {

// False positive rate at 95% recall: the share of negative pairs whose
// distance is at most the distance that accepts 95% of the positive pairs.
double Fpr95(std::vector<float> positive_distances, const std::vector<float>& negative_distances);

// Average precision of a ranking: `scores` (higher = more likely positive),
// `labels` 1/0; `num_positives` counts positives that were never retrieved too
// (0: the labelled positives). Ties are broken by input order.
double AveragePrecision(const std::vector<float>& scores, const std::vector<int>& labels, int num_positives = 0);

}  // namespace geodesc
