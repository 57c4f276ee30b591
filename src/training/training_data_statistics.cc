#include "training/training_data_statistics.h"

#include <algorithm>
#include <random>

#include "features/patch_sharpness.h"
#include "util/error.h"
#include "util/statistics.h"

namespace geodesc {

void TrainingDataStatisticsOptions::Check() const {
  geodesc::Check(sets >= 1 && set_size >= 2 && sharpness_patches >= 1,
                 "training-data: --sets, --set-size and --sharpness-patches must be positive (set size at least 2)");
}

namespace {

// Share of sampled match sets per scene.
std::vector<double> SetShares(const std::vector<SceneDataset>& scenes, const TrainingDataStatisticsOptions& o,
                              bool balanced, PairBatch* batch_out) {
  MatchSetSampling sampling;
  sampling.balanced = balanced;
  BatchSampler sampler(&scenes, o.include_too_similar, sampling);
  std::mt19937_64 rng(o.seed);
  PairBatch batch = sampler.Geometric(o.sets, o.set_size, rng);
  std::vector<double> share(scenes.size(), 0.0);
  for (size_t m = 0; m < static_cast<size_t>(o.sets); ++m) share[batch.a[m * static_cast<size_t>(o.set_size)].scene] += 1.0 / o.sets;
  if (batch_out) *batch_out = std::move(batch);
  return share;
}

}  // namespace

TrainingDataStatistics MeasureTrainingData(const std::vector<SceneDataset>& scenes,
                                           const TrainingDataStatisticsOptions& o) {
  o.Check();
  Check(!scenes.empty(), "training-data: no scenes");
  TrainingDataStatistics st;
  PairBatch batch;
  const std::vector<double> uniform = SetShares(scenes, o, false, &batch), balanced = SetShares(scenes, o, true, nullptr);

  // Overlapping rows within each sampled set (anchors: the a side).
  size_t within1 = 0, within4 = 0;
  const size_t n = static_cast<size_t>(o.set_size);
  for (size_t m = 0; m < static_cast<size_t>(o.sets); ++m) {
    for (size_t i = 0; i < n; ++i) {
      const PatchRef ri = batch.a[m * n + i];
      const PatchRecord& a = scenes[ri.scene].records[ri.patch];
      bool one = false, four = false;
      for (size_t j = 0; j < n && !one; ++j) {
        if (j == i) continue;
        const PatchRef rj = batch.a[m * n + j];
        const PatchRecord& b = scenes[rj.scene].records[rj.patch];
        if (b.point == a.point) continue;
        four = four || AnchorsOverlap(a, b, 4);
        one = one || AnchorsOverlap(a, b, 1);
      }
      within1 += one;
      within4 += four;
    }
  }
  st.rows = static_cast<size_t>(o.sets) * n;
  st.rows_overlapping_1_sigma = static_cast<double>(within1) / static_cast<double>(st.rows);
  st.rows_overlapping_4_sigma = static_cast<double>(within4) / static_cast<double>(st.rows);

  // Sharpness of patches drawn uniformly over all of them.
  size_t total_patches = 0;
  for (const SceneDataset& s : scenes) total_patches += s.records.size();
  Check(total_patches > 0, "training-data: the scenes hold no patches");
  std::mt19937_64 rng(o.seed + 1);
  std::uniform_int_distribution<size_t> any(0, total_patches - 1);
  std::vector<double> sharpness;
  for (int k = 0; k < o.sharpness_patches; ++k) {
    size_t i = any(rng), s = 0;
    while (i >= scenes[s].records.size()) i -= scenes[s++].records.size();
    sharpness.push_back(PatchSharpness(scenes[s].patches->patch(i), scenes[s].patches->patch_size()));
  }
  st.sharpness_mean = Mean(sharpness);
  st.sharpness_median = Median(sharpness);

  // Where the match sets come from.
  size_t eligible_total = 0;
  std::vector<size_t> eligible(scenes.size(), 0);
  for (size_t s = 0; s < scenes.size(); ++s)
    for (const ImagePairSet& p : scenes[s].pairs)
      if ((!p.too_similar || o.include_too_similar) && static_cast<int>(p.correspondences.size()) >= o.set_size)
        ++eligible[s], ++eligible_total;
  for (size_t s = 0; s < scenes.size(); ++s)
    st.scenes.push_back({scenes[s].name, static_cast<double>(scenes[s].records.size()) / static_cast<double>(total_patches),
                         eligible_total ? static_cast<double>(eligible[s]) / static_cast<double>(eligible_total) : 0.0,
                         uniform[s], balanced[s]});
  return st;
}

nlohmann::json TrainingDataStatistics::ToJson() const {
  nlohmann::json sc = nlohmann::json::array();
  for (const SceneShare& s : scenes)
    sc.push_back({{"scene", s.name}, {"patches", s.patches}, {"eligible_pairs", s.eligible_pairs},
                  {"sets_uniform", s.sets_uniform}, {"sets_balanced", s.sets_balanced}});
  return {{"rows", rows}, {"rows_overlapping_1_sigma", rows_overlapping_1_sigma},
          {"rows_overlapping_4_sigma", rows_overlapping_4_sigma},
          {"sharpness", {{"mean", sharpness_mean}, {"median", sharpness_median}}}, {"scenes", sc}};
}

}  // namespace geodesc
