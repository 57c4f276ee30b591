#include "evaluation/retrieval_benchmark.h"

#include <algorithm>
#include <set>

#include "colmap/sparse_model.h"
#include "features/feature_file.h"
#include "retrieval/vlad.h"
#include "util/error.h"

namespace geodesc {

void RetrievalBenchmarkOptions::Check() const {
  geodesc::Check(!features_dir.empty() && !codebook.empty(), "retrieval benchmark: features and codebook needed");
  geodesc::Check(!scene_models.empty(), "retrieval benchmark: no scene models given");
  geodesc::Check(!ks.empty(), "retrieval benchmark: no k given");
  for (int k : ks) geodesc::Check(k >= 1, "retrieval benchmark: k must be >= 1");
  geodesc::Check(min_shared_points >= 1, "retrieval benchmark: min_shared_points must be >= 1");
}

namespace {
// The co-visible image pairs of one model, as pairs of image names.
std::set<std::pair<std::string, std::string>> CovisiblePairs(const colmap::SparseModel& model, int min_shared) {
  std::map<std::pair<uint32_t, uint32_t>, int> shared;
  for (const auto& [id, point] : model.points3D) {
    std::set<uint32_t> seen;
    for (const colmap::TrackElement& t : point.track) seen.insert(t.image_id);
    for (auto a = seen.begin(); a != seen.end(); ++a)
      for (auto b = std::next(a); b != seen.end(); ++b) ++shared[{*a, *b}];
  }
  std::set<std::pair<std::string, std::string>> out;
  for (const auto& [p, n] : shared)
    if (n >= min_shared) out.insert(std::minmax(model.images.at(p.first).name, model.images.at(p.second).name));
  return out;
}
}  // namespace

RetrievalBenchmarkResult RunRetrievalBenchmark(const RetrievalBenchmarkOptions& options) {
  options.Check();
  const std::vector<std::string> names = FeatureDirectoryImages(options.features_dir);
  std::vector<std::string> scenes;
  Check(names.size() >= 2, options.features_dir + ": fewer than two feature files");
  // Ground truth, in collection names.
  std::set<std::pair<std::string, std::string>> covisible;
  for (const auto& [scene, dir] : options.scene_models)
    for (const auto& [a, b] : CovisiblePairs(colmap::ReadSparseModel(dir), options.min_shared_points))
      covisible.insert(std::minmax(scene + options.separator + a, scene + options.separator + b));
  size_t without_model = 0;
  for (const std::string& n : names) {
    const size_t at = n.find(options.separator);
    Check(at != std::string::npos, n + ": not named <scene>" + options.separator + "<file>");
    scenes.push_back(n.substr(0, at));
    // Scenes without an SfM model stay in as distractors: they have no co-visible pairs.
    without_model += options.scene_models.count(scenes.back()) == 0;
  }
  const VladCodebook codebook = ReadVladCodebook(options.codebook);
  cv::Mat vectors(static_cast<int>(names.size()), codebook.centers.rows * codebook.centers.cols, CV_32F);
  for (size_t i = 0; i < names.size(); ++i) {
    VladVector(codebook, ReadFeatureFile(options.features_dir + "/" + names[i] + ".gdf"))
        .copyTo(vectors.row(static_cast<int>(i)));
    if (options.progress) options.progress(i + 1, names.size());
  }
  RetrievalBenchmarkResult result;
  result.images = names.size();
  result.scenes = std::set<std::string>(scenes.begin(), scenes.end()).size();
  result.exhaustive_pairs = names.size() * (names.size() - 1) / 2;
  result.covisible_pairs = covisible.size();
  result.images_without_model = without_model;
  Check(!covisible.empty(), "retrieval benchmark: no co-visible pairs in the scene models");
  for (int k : options.ks) {
    RetrievalRecall row;
    row.k = k;
    size_t same = 0;
    for (auto [i, j] : RetrievalPairs(vectors, k)) {
      ++row.pairs;
      same += scenes[i] == scenes[j];
      row.covisible_found += covisible.count(std::minmax(names[i], names[j]));
    }
    row.recall = static_cast<double>(row.covisible_found) / static_cast<double>(covisible.size());
    row.same_scene = row.pairs ? static_cast<double>(same) / static_cast<double>(row.pairs) : 0;
    result.rows.push_back(row);
  }
  return result;
}

nlohmann::json RetrievalBenchmarkResult::ToJson() const {
  nlohmann::json j = {{"images", images}, {"scenes", scenes}, {"images_without_model", images_without_model},
                      {"exhaustive_pairs", exhaustive_pairs},
                      {"covisible_pairs", covisible_pairs}};
  for (const RetrievalRecall& r : rows)
    j["rows"].push_back({{"k", r.k}, {"pairs", r.pairs}, {"covisible_found", r.covisible_found},
                         {"recall", r.recall}, {"same_scene", r.same_scene}});
  return j;
}

}  // namespace geodesc
