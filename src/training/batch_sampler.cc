#include "training/batch_sampler.h"

#include <algorithm>
#include <numeric>
#include <unordered_map>

#include "util/error.h"

namespace geodesc {

void MatchSetSampling::Check() const {
  geodesc::Check(min_separation >= 0 && min_separation < 100, "config: set_min_separation must be in [0, 100)");
}

BatchSampler::BatchSampler(const std::vector<SceneDataset>* scenes, bool include_too_similar,
                           const MatchSetSampling& sets)
    : scenes_(scenes), options_(sets) {
  sets.Check();
  for (uint32_t s = 0; s < scenes->size(); ++s) {
    const SceneDataset& scene = (*scenes)[s];
    std::vector<size_t> mine;
    std::vector<double> weights;
    for (uint32_t p = 0; p < scene.pairs.size(); ++p) {
      const ImagePairSet& pair = scene.pairs[p];
      if (pair.too_similar && !include_too_similar) continue;
      if (pair.correspondences.size() < 2) continue;
      mine.push_back(pairs_.size());
      weights.push_back(static_cast<double>(pair.correspondences.size()));
      pairs_.emplace_back(s, p);
    }
    if (!mine.empty()) {
      scene_pairs_.push_back(std::move(mine));
      scene_pair_weights_.emplace_back(weights.begin(), weights.end());
    }
    std::unordered_map<uint32_t, std::vector<PatchRef>> by_point;
    for (uint32_t i = 0; i < scene.records.size(); ++i) by_point[scene.records[i].point].push_back({s, i});
    std::vector<uint32_t> points;
    for (auto& [point, refs] : by_point) if (refs.size() >= 2) points.push_back(point);
    std::sort(points.begin(), points.end());  // deterministic order
    for (uint32_t point : points) tracks_.push_back(std::move(by_point[point]));
  }
}

std::pair<uint32_t, uint32_t> BatchSampler::DrawPair(std::mt19937_64& rng) const {
  if (!options_.balanced) return pairs_[std::uniform_int_distribution<size_t>(0, pairs_.size() - 1)(rng)];
  const size_t s = std::uniform_int_distribution<size_t>(0, scene_pairs_.size() - 1)(rng);
  return pairs_[scene_pairs_[s][scene_pair_weights_[s](rng)]];
}

bool AnchorsOverlap(const PatchRecord& a, const PatchRecord& b, double sigmas) {
  const double larger = std::max(a.scale, b.scale), smaller = std::min(a.scale, b.scale);
  if (larger > 2 * smaller) return false;
  const double dx = a.x - b.x, dy = a.y - b.y, r = sigmas * larger;
  return dx * dx + dy * dy < r * r;
}

PairBatch BatchSampler::Geometric(int num_sets, int set_size, std::mt19937_64& rng) const {
  Check(!pairs_.empty(), "no image pairs to build match sets from (all too similar or too small?)");
  PairBatch batch;
  batch.num_sets = num_sets;
  batch.set_size = set_size;
  std::vector<uint32_t> order;
  for (int m = 0; m < num_sets; ++m) {
    // Draw pairs until one has enough correspondences for a full set.
    const ImagePairSet* pair = nullptr;
    uint32_t scene = 0;
    for (int tries = 0; tries < 1000; ++tries) {
      const auto [s, p] = DrawPair(rng);
      const ImagePairSet& candidate = (*scenes_)[s].pairs[p];
      if (static_cast<int>(candidate.correspondences.size()) >= set_size) {
        pair = &candidate;
        scene = s;
        break;
      }
    }
    Check(pair != nullptr, "no image pair has " + std::to_string(set_size) + " correspondences for a match set");
    order.resize(pair->correspondences.size());
    std::iota(order.begin(), order.end(), 0u);
    auto add = [&](uint32_t k) {
      const Correspondence& c = pair->correspondences[k];
      batch.a.push_back({scene, c.patch_a});
      batch.b.push_back({scene, c.patch_b});
      batch.s_patch.push_back(c.s_patch);
    };
    if (options_.min_separation <= 0) {
      // Partial Fisher-Yates: the first set_size entries become a uniform sample.
      for (int i = 0; i < set_size; ++i) {
        size_t j = std::uniform_int_distribution<size_t>(static_cast<size_t>(i), order.size() - 1)(rng);
        std::swap(order[static_cast<size_t>(i)], order[j]);
        add(order[static_cast<size_t>(i)]);
      }
      continue;
    }
    // The same draw, setting aside rows whose anchors overlap an accepted one.
    const std::vector<PatchRecord>& records = (*scenes_)[scene].records;
    std::vector<uint32_t> accepted, set_aside;
    for (size_t i = 0; i < order.size() && static_cast<int>(accepted.size()) < set_size; ++i) {
      size_t j = std::uniform_int_distribution<size_t>(i, order.size() - 1)(rng);
      std::swap(order[i], order[j]);
      const PatchRecord& candidate = records[pair->correspondences[order[i]].patch_a];
      bool overlaps = false;
      for (uint32_t k : accepted)
        if (AnchorsOverlap(candidate, records[pair->correspondences[k].patch_a], options_.min_separation)) {
          overlaps = true;
          break;
        }
      (overlaps ? set_aside : accepted).push_back(order[i]);
    }
    for (size_t i = 0; static_cast<int>(accepted.size()) < set_size; ++i) accepted.push_back(set_aside[i]);
    for (uint32_t k : accepted) add(k);
  }
  return batch;
}

PairBatch BatchSampler::Random(int count, std::mt19937_64& rng) const {
  Check(static_cast<size_t>(count) <= tracks_.size(),
        "only " + std::to_string(tracks_.size()) + " tracks for a random batch of " + std::to_string(count));
  PairBatch batch;
  batch.num_sets = 1;
  batch.set_size = count;
  // Floyd's algorithm: `count` distinct tracks.
  std::vector<size_t> chosen;
  std::unordered_map<size_t, bool> taken;
  const size_t n = tracks_.size();
  for (size_t j = n - static_cast<size_t>(count); j < n; ++j) {
    size_t t = std::uniform_int_distribution<size_t>(0, j)(rng);
    if (taken.count(t)) t = j;
    taken[t] = true;
    chosen.push_back(t);
  }
  // Floyd's subset is uniform but its order is not (late slots often hold j
  // itself): shuffle, so that position carries no information.
  std::shuffle(chosen.begin(), chosen.end(), rng);
  for (size_t t : chosen) {
    const std::vector<PatchRef>& track = tracks_[t];
    size_t i = std::uniform_int_distribution<size_t>(0, track.size() - 1)(rng);
    size_t j = std::uniform_int_distribution<size_t>(0, track.size() - 2)(rng);
    if (j >= i) ++j;
    batch.a.push_back(track[i]);
    batch.b.push_back(track[j]);
    batch.s_patch.push_back(1.0f);  // unknown for random pairs; unused by their losses
  }
  return batch;
}

}  // namespace geodesc
