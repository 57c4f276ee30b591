// How well retrieval pairs (retrieval/vlad.h) find the image pairs that
// really overlap: a collection made of several scenes, each with an SfM
// model, its images named "<scene><separator><file name>". A pair is
// co-visible when the two images share at least `min_shared_points` 3D points
// of their scene's model; recall at k is the share of co-visible pairs among
// the retrieval pairs of each image with its k nearest. Images of scenes
// without a model take part as distractors.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "util/progress.h"

namespace geodesc {

struct RetrievalBenchmarkOptions {
  std::string features_dir;                          // .gdf files of the whole collection
  std::string codebook;                              // .gdv
  std::map<std::string, std::string> scene_models;   // scene -> sparse model directory
  std::string separator = "__";
  std::vector<int> ks = {5, 10, 20, 40};
  int min_shared_points = 15;
  ProgressCallback progress;                         // over the images' VLAD vectors
  void Check() const;
};

struct RetrievalRecall {
  int k = 0;
  size_t pairs = 0;              // retrieval pairs chosen
  size_t covisible_found = 0;
  double recall = 0;             // covisible_found / covisible pairs
  double same_scene = 0;         // share of chosen pairs within one scene
};

struct RetrievalBenchmarkResult {
  size_t images = 0, scenes = 0;
  size_t images_without_model = 0;  // of scenes with no SfM model: distractors only
  size_t exhaustive_pairs = 0, covisible_pairs = 0;
  std::vector<RetrievalRecall> rows;
  nlohmann::json ToJson() const;
};

RetrievalBenchmarkResult RunRetrievalBenchmark(const RetrievalBenchmarkOptions& options);

}  // namespace geodesc
