// Pair selection for large collections from a directory of .gdf files:
// exhaustive, sequential:N, or retrieval:K (each image with its K nearest by
// VLAD over its own descriptors, retrieval/vlad.h), written as a pairs file of
// "name1 name2" lines for match-pairs or colmap-export --pairs. And the
// codebook that retrieval needs, trained on training-scene images only.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "describe/feature_extractor.h"
#include "retrieval/vlad.h"
#include "util/progress.h"

namespace geodesc {

struct PairSelectionOptions {
  std::string features_dir;
  std::string scheme = "exhaustive";  // exhaustive | sequential:N | retrieval:K
  std::string codebook;               // .gdv file, for retrieval
  ProgressCallback progress;          // over the images read (retrieval)
  void Check() const;
};

// Image-name pairs, the first before the second in the sorted list.
std::vector<std::pair<std::string, std::string>> SelectPairsFromFeatures(const PairSelectionOptions& options);

struct CodebookTrainingOptions {
  ExtractionOptions extraction;        // the descriptor and model the codebook is for
  std::vector<std::string> images;     // training images (never evaluation data)
  int descriptors_per_image = 500;     // the strongest keypoints of each
  VladTrainingOptions vlad;
  ProgressCallback progress;           // over the images
  void Check() const;
};

VladCodebook TrainCodebookOnImages(const CodebookTrainingOptions& options);

}  // namespace geodesc
