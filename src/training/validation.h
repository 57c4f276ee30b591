// Held-out validation of a descriptor on prepared scenes: the figures the
// trainer logs every N steps, and `geodesc eval patches` for any model or the
// SIFT baseline on the same pairs.
//
// Positives for FPR95 are two random observations of one track, which spans
// every viewpoint change the scene has. Where a share q > 5% of such pairs is
// beyond any descriptor (extreme baselines, occlusion), FPR95 sits at
// 1 - 0.05 / q whatever the model, so the figures also include FPR95 on the
// geometrically similar match-set pairs (S_patch >= 0.5), FPR95 against the
// hard negatives within each match set, the average precision, and the share
// of positives farther apart than the median negative (an estimate of q).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "training/batch_sampler.h"

namespace geodesc {

struct ValidationSet {
  PairBatch sets;                   // match sets for top-1 accuracy within a pair
  PairBatch positives, negatives;   // pairs for FPR95 (distinct tracks); negatives.a = positives.a,
                                    // negatives.b = other positives' b
};

// The pairs drawn from `scenes` with `seed` (the trainer passes its config seed).
// `num_sets` match sets (the trainer: 32); the random pairs come after them
// in the same random stream, so they depend on num_sets too.
ValidationSet MakeValidationSet(const std::vector<SceneDataset>* scenes, int set_size, uint64_t seed,
                                int num_sets = 32);

// Unit-norm descriptors of `refs`, one CV_32F row each.
using PatchDescriptorFn = std::function<cv::Mat(const std::vector<PatchRef>& refs)>;

struct ValidationMetrics {
  double fpr95 = 1;                 // random track pairs vs random negatives
  double matchset_accuracy = 0;     // top-1 within each match set
  double fpr95_similar = 1;         // match-set pairs with S_patch >= 0.5 vs the negatives
  double fpr95_matchset = 1;        // match-set pairs vs every other pairing within their set
                                    // (hard negatives: same image pair, often nearby)
  double average_precision = 0;     // positives ranked among positives + negatives by distance
  double far_positives = 1;         // share of positives beyond the median negative distance
  int positives = 0, similar_positives = 0, negatives = 0, matchset_negatives = 0;
  nlohmann::json ToJson() const;
};

// The distances behind the figures, for histograms.
struct ValidationDistances {
  std::vector<float> positives, similar_positives, negatives, matchset_negatives;
};

ValidationMetrics Validate(const ValidationSet& set, const PatchDescriptorFn& describe,
                           ValidationDistances* distances = nullptr);

}  // namespace geodesc
