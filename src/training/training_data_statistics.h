// Measurements of prepared training data that bear on how well a model
// trained on it generalises (the training study): how often the rows of a
// match set are not true negatives of each other (their anchor windows
// overlap), how sharp the patches are, and how the match sets are spread over
// the scenes. `geodesc eval training-data` prints and writes them.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dataset/scene_dataset.h"
#include "training/batch_sampler.h"

namespace geodesc {

struct TrainingDataStatisticsOptions {
  int sets = 2000;          // match sets sampled, as the trainer draws them
  int set_size = 64;
  int sharpness_patches = 5000;  // patches drawn uniformly for the sharpness
  bool include_too_similar = false;
  uint64_t seed = 1;
  void Check() const;
};

struct SceneShare {
  std::string name;
  double patches = 0;        // share of all patches
  double eligible_pairs = 0; // share of the image pairs a match set can come from
  double sets_uniform = 0;   // share of sampled match sets, every pair equally likely (the default)
  double sets_balanced = 0;  // the same with balanced_pairs
};

struct TrainingDataStatistics {
  // Share of match-set rows with another row of the set, a different 3D
  // point, whose anchor lies within 1 / 4 sigma (the larger keypoint's, at a
  // scale within 2x): heavily overlapping windows labelled as negatives.
  double rows_overlapping_1_sigma = 0, rows_overlapping_4_sigma = 0;
  size_t rows = 0;
  double sharpness_mean = 0, sharpness_median = 0;  // patch_sharpness.h, over the drawn patches
  std::vector<SceneShare> scenes;
  nlohmann::json ToJson() const;
};

TrainingDataStatistics MeasureTrainingData(const std::vector<SceneDataset>& scenes,
                                           const TrainingDataStatisticsOptions& options);

}  // namespace geodesc
