#include "pipeline/pair_matching.h"

#include <deque>
#include <map>
#include <memory>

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
  verification.Check();
}

namespace {
// One image's float descriptors and keypoints (guided matching needs them).
struct CachedFeatures {
  cv::Mat descriptors;
  Keypoints keypoints;
};

// The features of recently used images: a shard's pairs come in the pairs
// list's order, where neighbours share an image.
class FeatureCache {
 public:
  FeatureCache(const std::string& dir, const std::vector<std::string>& names, size_t capacity)
      : dir_(dir), names_(names), capacity_(capacity) {}
  // Shared: fetching another image may evict this one while it is in use.
  std::shared_ptr<const CachedFeatures> Get(int i) {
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
    if (first_.empty()) first_ = path, kind_ = f.kind, model_id_ = f.model_id, description_ = f.description;
    Check(f.kind == kind_ && f.model_id == model_id_,
          path + ": made by " + DescriptorKindName(f.kind) + (f.model_id.empty() ? "" : " model " + f.model_id) +
              ", unlike " + first_ + " (" + DescriptorKindName(kind_) +
              (model_id_.empty() ? "" : " model " + model_id_) + "); extract every image the same way");
    Check(f.description == description_, path + ": described on " + f.description.Name() + ", unlike " + first_ +
                                             " (" + description_.Name() + "); extract every image the same way");
    auto cached = std::make_shared<CachedFeatures>();
    cached->descriptors = FloatDescriptors(f);
    cached->keypoints = std::move(f.keypoints);
    return cache_[i] = cached;
  }

 private:
  std::string dir_;
  const std::vector<std::string>& names_;
  size_t capacity_;
  std::map<int, std::shared_ptr<const CachedFeatures>> cache_;
  std::deque<int> order_;
  std::string first_, model_id_;
  DescriptorKind kind_ = DescriptorKind::kGeoDesc;
  DescriptionSettings description_;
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
  FeatureCache cache(options.features_dir, names, options.cached_images);
  const PairVerificationOptions verification = WithMatchingOf(options.verification, options.matching);
  std::vector<PairMatches> written;
  for (size_t k = 0; k < mine.size(); ++k) {
    auto [i, j] = pairs[mine[k]];
    const std::shared_ptr<const CachedFeatures> a = cache.Get(i), b = cache.Get(j);
    std::vector<Match> m = MatchDescriptors(a->descriptors, b->descriptors, options.matching);
    m = VerifiedPairMatches(a->descriptors, b->descriptors, a->keypoints, b->keypoints, std::move(m), verification);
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
