// Fitting the compact-descriptor PCA (features/descriptor_pca.h) of one GeoDesc
// model: its descriptors of the given images (training scenes only: the CLI,
// `geodesc train-pca`, refuses ../shared/data/eval), a random subset of each
// image's, then FitDescriptorPca.
#pragma once

#include <string>
#include <vector>

#include "describe/feature_extractor.h"
#include "features/descriptor_pca.h"
#include "util/progress.h"

namespace geodesc {

struct PcaFitOptions {
  ExtractionOptions extraction;  // kind GeoDesc, dims 0 (the full descriptors)
  int per_image = 2000;          // descriptors kept per image (a random subset; all if fewer)
  int max_side = 1600;           // images scaled down to this longer side first (0: as they are)
  bool whiten = false;
  uint64_t seed = 1;
  void Check() const;
};

// `images`: image paths. The result names the model (model_id), the images
// and their folders (source).
DescriptorPca FitPcaOnImages(const std::vector<std::string>& images, const PcaFitOptions& options,
                             const ProgressCallback& progress = nullptr);

}  // namespace geodesc
