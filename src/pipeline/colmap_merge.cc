#include "pipeline/colmap_merge.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "colmap/database.h"
#include "features/feature_file.h"
#include "image/image_io.h"
#include "matching/match_file.h"
#include "pipeline/colmap_export.h"
#include "pipeline/feature_directory.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {
namespace fs = std::filesystem;

void ColmapMergeOptions::Check() const {
  geodesc::Check(!images_dir.empty(), "no image directory given");
  geodesc::Check(!features_dir.empty(), "no feature directory given");
  geodesc::Check(!match_files.empty(), "no match files given");
  geodesc::Check(min_matches >= 0, "min_matches must be >= 0");
}

ColmapMergeResult MergeIntoColmap(const std::string& database_path, const ColmapMergeOptions& options) {
  options.Check();
  colmap::CheckNotLocked(database_path, 2000);
  Timer timer;
  ColmapMergeResult result;
  std::vector<std::string> images;
  std::map<std::string, int> index;
  for (const std::string& p : ListImages(options.images_dir)) {
    index[fs::path(p).filename().string()] = static_cast<int>(images.size());
    images.push_back(fs::path(p).filename().string());
  }
  // Every image needs its features before anything is written.
  for (const std::string& name : images) {
    const std::string path = FeatureFilePath(options.features_dir, name);
    std::error_code ec;
    Check(fs::is_regular_file(path, ec), path + ": missing (extract every image before the merge)");
  }
  std::vector<IndexedPairMatches> matched;
  std::map<std::pair<int, int>, std::string> source;
  for (const std::string& file : options.match_files) {
    for (PairMatches& p : ReadMatchFile(file)) {
      auto a = index.find(p.name0), b = index.find(p.name1);
      Check(a != index.end() && b != index.end(),
            file + ": image " + (a == index.end() ? p.name0 : p.name1) + " is not in " + options.images_dir);
      Check(a->second != b->second, file + ": pair of " + p.name0 + " with itself");
      const int i = std::min(a->second, b->second), j = std::max(a->second, b->second);
      auto [it, fresh] = source.emplace(std::make_pair(i, j), file);
      Check(fresh, "pair " + p.name0 + " " + p.name1 + " is in " + it->second + " and in " + file +
                       " (shards of different runs?)");
      if (static_cast<int>(p.matches.size()) < options.min_matches) continue;
      if (a->second > b->second)
        for (Match& m : p.matches) std::swap(m.a, m.b);
      result.matches += p.matches.size();
      matched.push_back({i, j, std::move(p.matches)});
    }
  }
  // The database's pair order must not depend on how the pairs were split.
  std::sort(matched.begin(), matched.end(),
            [](const IndexedPairMatches& x, const IndexedPairMatches& y) { return std::tie(x.i, x.j) < std::tie(y.i, y.j); });
  result.pairs_path = WriteColmapDatabase(
      database_path, images,
      [&](size_t i) {
        FeatureSet f = ReadFeatureFile(FeatureFilePath(options.features_dir, images[i]));
        result.keypoints += f.size();
        if (options.progress) options.progress(i + 1, images.size());
        return f;
      },
      matched, options.single_camera);
  result.images = images.size();
  result.pairs = matched.size();
  result.seconds = timer.Seconds();
  return result;
}

}  // namespace geodesc
