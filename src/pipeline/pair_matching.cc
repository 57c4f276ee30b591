#include "pipeline/pair_matching.h"

#include <deque>
#include <map>

#include "features/feature_file.h"
#include "matching/match_file.h"
#include "pipeline/feature_directory.h"
#include "pipeline/image_pairs.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {

void PairMatchingOptions::Check() const {
  matching.Check();
  shard.Check();
  geodesc::Check(!features_dir.empty(), "no feature directory given");
  geodesc::Check(min_matches >= 0, "min_matches must be >= 0");
  geodesc::Check(cached_images >= 2, "at least two feature sets must fit in the cache");
}

namespace {
// The float descriptors of recently used images: a shard's pairs come in
// the pairs list's order, where neighbours share an image.
class DescriptorCache {
 public:
  DescriptorCache(const std::string& dir, const std::vector<std::string>& names, size_t capacity)
      : dir_(dir), names_(names), capacity_(capacity) {}
  cv::Mat Get(int i) {
    auto it = cache_.find(i);
    if (it != cache_.end()) return it->second;
    if (order_.size() >= capacity_) {
      cache_.erase(order_.front());
      order_.pop_front();
    }
    order_.push_back(i);
    const std::string path = dir_ + "/" + names_[i] + ".gdf";
    FeatureSet f = ReadFeatureFile(path);
    // Descriptors of two models (or SIFT and GeoDesc) are not comparable.
    if (first_.empty()) first_ = path, kind_ = f.kind, model_id_ = f.model_id;
    Check(f.kind == kind_ && f.model_id == model_id_,
          path + ": made by " + DescriptorKindName(f.kind) + (f.model_id.empty() ? "" : " model " + f.model_id) +
              ", unlike " + first_ + " (" + DescriptorKindName(kind_) +
              (model_id_.empty() ? "" : " model " + model_id_) + "); extract every image the same way");
    return cache_[i] = FloatDescriptors(f);
  }

 private:
  std::string dir_;
  const std::vector<std::string>& names_;
  size_t capacity_;
  std::map<int, cv::Mat> cache_;
  std::deque<int> order_;
  std::string first_, model_id_;
  DescriptorKind kind_ = DescriptorKind::kGeoDesc;
};
}  // namespace

PairMatchingResult MatchPairsToFile(const PairMatchingOptions& options, const std::string& out_path) {
  options.Check();
  Timer timer;
  PairMatchingResult result;
  const std::vector<std::string> names = FeatureDirectoryImages(options.features_dir);
  result.images = names.size();
  const std::vector<std::pair<int, int>> pairs = SelectImagePairs(names, options.pairs);
  const std::vector<size_t> mine = ShardIndices(pairs.size(), options.shard);
  result.pairs_assigned = mine.size();
  DescriptorCache cache(options.features_dir, names, options.cached_images);
  std::vector<PairMatches> written;
  for (size_t k = 0; k < mine.size(); ++k) {
    auto [i, j] = pairs[mine[k]];
    // Headers by value: fetching j may evict i, and the copy keeps its data alive.
    const cv::Mat a = cache.Get(i), b = cache.Get(j);
    std::vector<Match> m = MatchDescriptors(a, b, options.matching);
    if (static_cast<int>(m.size()) >= options.min_matches) {
      result.matches += m.size();
      written.push_back({names[i], names[j], std::move(m)});
    }
    if (options.progress) options.progress(k + 1, mine.size());
  }
  result.pairs_written = written.size();
  WriteMatchFile(out_path, written);
  result.seconds = timer.Seconds();
  return result;
}

}  // namespace geodesc
