// The last step of sharded matching: the feature files of an image directory
// and the .gdmatches files of every shard into one COLMAP database, written
// as colmap-export writes it (pipeline/colmap_export.h), so that the same
// features and pairs give the same database however the work was split.
// Nothing is written unless every image has its feature file and no pair
// comes twice.
#pragma once

#include <string>
#include <vector>

#include "util/progress.h"

namespace geodesc {

struct ColmapMergeOptions {
  std::string images_dir;    // the images, as later given to colmap mapper
  std::string features_dir;  // <image file name>.gdf for each of them
  std::vector<std::string> match_files;
  bool single_camera = false;
  int min_matches = 15;      // pairs with fewer are left out (a shard may have used a lower bound)
  ProgressCallback progress; // over the images written
  void Check() const;
};

struct ColmapMergeResult {
  size_t images = 0, keypoints = 0, pairs = 0, matches = 0;
  std::string pairs_path;  // "<database>.pairs.txt"
  double seconds = 0;
};

ColmapMergeResult MergeIntoColmap(const std::string& database_path, const ColmapMergeOptions& options);

}  // namespace geodesc
