#include "pipeline/feature_directory.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "describe/pipelined_extraction.h"
#include "features/feature_file.h"
#include "features/hloc_feature_file.h"
#include "image/image_io.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {
namespace fs = std::filesystem;

void FeatureDirectoryOptions::Check() const {
  extraction.Check();
  shard.Check();
  geodesc::Check(!out_dir.empty() || (shard.whole() && !skip_existing),
                 "a shard or --skip-existing needs an output directory of feature files");
  geodesc::Check(!images.empty(), "no images to extract");
}

std::string FeatureFilePath(const std::string& out_dir, const std::string& image_path) {
  return (fs::path(out_dir) / (fs::path(image_path).filename().string() + ".gdf")).string();
}

namespace {
// Whether `path` holds features this extractor would write: a damaged file,
// or one from another descriptor, model, description, dimension or dtype, is
// extracted again.
bool IsReusable(const std::string& path, const FeatureExtractor& extractor, bool* damaged) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  try {
    FeatureSet f = ReadFeatureFile(path);
    const ExtractionOptions& o = extractor.options();
    const int dims = o.dims > 0 ? o.dims : 128;
    // Affine frames without a single shape: a version 1 file, which stored none
    // (its patches were cut on shapes a database would never see).
    const bool shapes_lost = IsAffine(f.description.frames) && !f.keypoints.empty() &&
                             std::none_of(f.keypoints.begin(), f.keypoints.end(),
                                          [](const Keypoint& k) { return k.HasAffineShape(); });
    return f.kind == o.kind && f.model_id == extractor.model_id() && f.description == extractor.description() &&
           (f.descriptors.empty() || f.descriptors.cols == dims) && f.quantized() == o.quantize && !shapes_lost;
  } catch (const Error&) {
    *damaged = true;
    return false;
  }
}
}  // namespace

FeatureDirectoryResult ExtractFeatureDirectory(const FeatureDirectoryOptions& options, HlocFeatureWriter* hloc,
                                               const std::vector<std::string>& names) {
  options.Check();
  const bool skip = options.skip_existing || !options.shard.whole();
  Check(!hloc || !skip, "an hloc features file needs every image: not with --shard or --skip-existing");
  Check(!hloc || names.size() == options.images.size(), "one hloc name per image needed");
  // Two images with one file name would write one feature file.
  std::map<std::string, std::string> by_file;
  for (const std::string& p : options.out_dir.empty() ? std::vector<std::string>{} : options.images) {
    auto [it, fresh] = by_file.emplace(fs::path(p).filename().string(), p);
    Check(fresh, p + " and " + it->second + " would share the feature file " + it->first + ".gdf");
  }
  Check(!options.out_dir.empty() || hloc, "give an output directory, an hloc features file or both");
  std::error_code ec;
  if (!options.out_dir.empty()) {
    fs::create_directories(options.out_dir, ec);
    Check(fs::is_directory(options.out_dir), options.out_dir + ": cannot create output directory");
  }

  Timer timer;
  FeatureExtractor extractor(options.extraction);
  FeatureDirectoryResult result;
  std::vector<size_t> todo;
  for (size_t i : ShardIndices(options.images.size(), options.shard)) {
    ++result.assigned;
    bool damaged = false;
    if (skip && IsReusable(FeatureFilePath(options.out_dir, options.images[i]), extractor, &damaged)) {
      ++result.kept;
      continue;
    }
    if (damaged || (skip && fs::exists(FeatureFilePath(options.out_dir, options.images[i]), ec))) ++result.replaced;
    todo.push_back(i);
  }
  // Detection and cropping of image k+1 overlap the network on image k.
  ExtractPipelined(
      extractor, todo.size(),
      [&](size_t k) { return LoadGrayImage(options.images[todo[k]], 16, options.extraction.max_image_pixels); },
      [&](size_t k, FeatureSet&& f) {
        const size_t i = todo[k];
        result.keypoints += f.size();
        if (hloc) hloc->Add(names[i], f);
        if (!options.out_dir.empty()) WriteFeatureFile(FeatureFilePath(options.out_dir, options.images[i]), f);
        ++result.extracted;
        if (options.progress) options.progress(k + 1, todo.size());
      });
  result.seconds = timer.Seconds();
  return result;
}

}  // namespace geodesc
