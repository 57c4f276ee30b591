// Extraction of many images into a directory of .gdf feature files, one per
// image (<file name>.gdf), optionally only one shard's share of them and
// keeping files already there: a killed or re-queued worker redoes only the
// images it has not finished. Files are written atomically, and shards of one
// list never share an image, so workers never touch each other's files.
#pragma once

#include <string>
#include <vector>

#include "describe/feature_extractor.h"
#include "features/feature_file.h"
#include "pipeline/shard.h"
#include "util/progress.h"

namespace geodesc {

class HlocFeatureWriter;

struct FeatureDirectoryOptions {
  ExtractionOptions extraction;
  std::vector<std::string> images;  // image paths; a shard is taken of them in this order
  std::string out_dir;              // created if missing; empty: no .gdf files (hloc only)
  Shard shard;
  // Keep an existing file that is valid (checksum) and made by the same
  // descriptor, model and dtype; implied by a shard other than the whole.
  bool skip_existing = false;
  ProgressCallback progress;
  void Check() const;
};

struct FeatureDirectoryResult {
  size_t assigned = 0;   // images in this shard
  size_t extracted = 0;  // written now
  size_t kept = 0;       // valid files left as they were
  size_t replaced = 0;   // damaged or other-model files among the extracted
  size_t keypoints = 0;  // of the extracted images
  double seconds = 0;
};

// "<out_dir>/<image file name>.gdf"
std::string FeatureFilePath(const std::string& out_dir, const std::string& image_path);

// `hloc` (optional) receives every extracted image's features under `names`
// (same order as options.images); it is refused with a shard or skipping, since
// kept images would be missing from it.
FeatureDirectoryResult ExtractFeatureDirectory(const FeatureDirectoryOptions& options,
                                               HlocFeatureWriter* hloc = nullptr,
                                               const std::vector<std::string>& names = {});

}  // namespace geodesc
