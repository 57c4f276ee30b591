// Training batches (paper §3.4). Geometric batches: N2 match sets of N1
// correspondences, each set drawn from one image pair (pairs with S_image
// above the threshold excluded), so a batch holds the hard, spatially close and
// repetitive patches of real pair matching. Random batches (the L2-Net/HardNet
// baseline): pairs drawn from the whole database, one pair per track.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "dataset/scene_dataset.h"

namespace geodesc {

struct PatchRef {
  uint32_t scene;
  uint32_t patch;
};

// A batch of pairs: a[i] matches b[i]; for geometric batches pairs come in
// consecutive groups of `set_size`, one group per match set.
struct PairBatch {
  std::vector<PatchRef> a, b;
  std::vector<float> s_patch;
  int num_sets = 1;
  int set_size = 0;
  size_t size() const { return a.size(); }
};

// How match sets are drawn; the defaults are the paper's (and the validation
// sets', which must not change between runs).
struct MatchSetSampling {
  // false: every eligible image pair equally likely. true: a scene uniformly,
  // then a pair with probability proportional to its correspondences, so that
  // scenes with many small pairs (turntables) do not dominate and small pairs
  // are not reused almost whole.
  bool balanced = false;
  // 0: off. Else a candidate row whose anchor keypoint lies within
  // min_separation x the larger sigma of an accepted row's anchor, at a scale
  // within a factor 2, is set aside: the two windows overlap, so the other
  // point is no true negative. Set-aside rows fill a set only when the pair
  // has too few separated ones.
  double min_separation = 0;
  void Check() const;
};

// Whether b's anchor keypoint lies within `sigmas` x the larger sigma of a's,
// at a scale within a factor 2: the two patch windows overlap heavily.
bool AnchorsOverlap(const PatchRecord& a, const PatchRecord& b, double sigmas);

class BatchSampler {
 public:
  BatchSampler(const std::vector<SceneDataset>* scenes, bool include_too_similar, const MatchSetSampling& sets = {});
  // N2 match sets of N1 correspondences.
  PairBatch Geometric(int num_sets, int set_size, std::mt19937_64& rng) const;
  // `count` pairs from `count` distinct tracks.
  PairBatch Random(int count, std::mt19937_64& rng) const;

  size_t num_eligible_pairs() const { return pairs_.size(); }
  size_t num_tracks() const { return tracks_.size(); }

 private:
  // An eligible pair (scene, pair index) drawn as options_ says.
  std::pair<uint32_t, uint32_t> DrawPair(std::mt19937_64& rng) const;

  const std::vector<SceneDataset>* scenes_;
  MatchSetSampling options_;
  std::vector<std::pair<uint32_t, uint32_t>> pairs_;  // (scene, pair index) usable for match sets
  // Balanced drawing: the scenes that have eligible pairs, and per scene the
  // indices into pairs_ with weights proportional to correspondences.
  std::vector<std::vector<size_t>> scene_pairs_;
  mutable std::vector<std::discrete_distribution<size_t>> scene_pair_weights_;
  std::vector<std::vector<PatchRef>> tracks_;         // observations of each point with >= 2
  int min_set_size_ = 64;
};

}  // namespace geodesc
