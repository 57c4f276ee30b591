// Descriptor metrics shared by validation and the benchmarks.
#pragma once

#include <cstddef>
#include <vector>

namespace geodesc {

// False positive rate at 95% recall: the share of negative pairs whose
// distance is at most the distance that accepts 95% of the positive pairs.
double Fpr95(std::vector<float> positive_distances, const std::vector<float>& negative_distances);

// Average precision of a ranking: `scores` (higher = more likely positive),
// `labels` 1/0; `num_positives` counts positives that were never retrieved too
// (0: the labelled positives). Ties are broken by input order.
double AveragePrecision(const std::vector<float>& scores, const std::vector<int>& labels, int num_positives = 0);

// The HPatches benchmark's AP (hpatches-benchmark utils/metrics.py `pr`): the
// trapezoidal area under the precision-recall curve that starts at
// (recall 0, precision 1), over the ranking by descending score with ties in
// input order; entries scored -inf are never retrieved; `num_positives` > 0
// counts positives missing from the list.
double TrapezoidalAveragePrecision(const std::vector<float>& scores, const std::vector<int>& labels,
                                   size_t num_positives = 0);

// The same from the 0-based ranks of the retrieved positives in the ranking
// (ascending), out of `num_positives`.
double TrapezoidalAveragePrecisionFromRanks(const std::vector<size_t>& positive_ranks, size_t num_positives);

// Area under the ROC curve (trapezoidal, as utils/metrics.py `roc`), same ranking.
double RocAuc(const std::vector<float>& scores, const std::vector<int>& labels);

}  // namespace geodesc
