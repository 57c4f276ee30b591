#include "sfm/match_sets.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>

#include "util/error.h"

namespace geodesc {

void MatchSetOptions::Check() const {
  similarity.Check();
  geodesc::Check(std::isfinite(max_image_similarity),
                 "match sets: max_image_similarity must be finite");
  geodesc::Check(min_matches >= 1,
                 "match sets: min_matches must be >= 1, got " + std::to_string(min_matches));
}

MatchSets BuildMatchSets(const SceneGeometry& scene, const std::vector<bool>& keep,
                         const std::vector<Eigen::Vector3d>& normals,
                         const MatchSetOptions& options) {
  options.Check();
  CheckSceneGeometry(scene, "BuildMatchSets");
  CheckKeepMask(scene, keep, "BuildMatchSets");
  Check(normals.size() == scene.points.size(),
        "BuildMatchSets: " + std::to_string(normals.size()) + " normals for " +
            std::to_string(scene.points.size()) + " points");

  std::vector<Eigen::Vector3d> centres(scene.cameras.size());
  for (size_t c = 0; c < centres.size(); ++c) centres[c] = scene.cameras[c].Centre();
  const uint64_t num_images = scene.cameras.size();

  MatchSets out;
  MatchSetStats& stats = out.stats;
  std::unordered_map<uint64_t, size_t> pair_index;  // i * num_images + j -> out.pairs
  std::vector<int> usable;                          // track indices, reused per point
  std::vector<int> image_count(num_images, 0);      // observations per image of one point

  for (size_t p = 0; p < scene.points.size(); ++p) {
    if (!IsKept(keep, p)) {
      ++stats.points_discarded;
      continue;
    }
    const Eigen::Vector3d& n = normals[p];
    if (!n.allFinite() || n.squaredNorm() == 0) {
      ++stats.points_without_normal;
      continue;
    }
    const ScenePoint& point = scene.points[p];
    for (const Observation& o : point.track) ++image_count[o.image];
    usable.clear();
    for (size_t t = 0; t < point.track.size(); ++t) {
      const int image = point.track[t].image;
      if (image_count[image] == 1 && (centres[image] - point.xyz).squaredNorm() > 0) {
        usable.push_back(static_cast<int>(t));
      } else {
        ++stats.observations_ambiguous;
      }
    }
    for (const Observation& o : point.track) image_count[o.image] = 0;
    if (usable.size() < 2) continue;
    ++stats.points_used;

    // Order by image so that every pair comes out as image_i < image_j.
    std::sort(usable.begin(), usable.end(),
              [&](int a, int b) { return point.track[a].image < point.track[b].image; });
    for (size_t a = 0; a < usable.size(); ++a) {
      for (size_t b = a + 1; b < usable.size(); ++b) {
        const Observation& oi = point.track[usable[a]];
        const Observation& oj = point.track[usable[b]];
        const uint64_t key = static_cast<uint64_t>(oi.image) * num_images + oj.image;
        auto [it, inserted] = pair_index.try_emplace(key, out.pairs.size());
        if (inserted) {
          out.pairs.emplace_back();
          out.pairs.back().image_i = oi.image;
          out.pairs.back().image_j = oj.image;
        }
        PatchCorrespondence c;
        c.point = static_cast<int>(p);
        c.track_i = usable[a];
        c.track_j = usable[b];
        c.keypoint_i = oi.keypoint;
        c.keypoint_j = oj.keypoint;
        c.s_patch = PatchSimilarity(point.xyz, n, centres[oi.image], centres[oj.image],
                                    options.similarity);
        out.pairs[it->second].matches.push_back(c);
      }
    }
  }

  // Drop small pairs, compute S_image, order by (image_i, image_j).
  std::vector<ImagePairMatchSet> pairs;
  pairs.reserve(out.pairs.size());
  for (ImagePairMatchSet& set : out.pairs) {
    if (static_cast<int>(set.matches.size()) < options.min_matches) continue;
    double sum = 0;
    for (const PatchCorrespondence& c : set.matches) sum += c.s_patch;
    set.image_similarity = sum / static_cast<double>(set.matches.size());
    set.too_similar = set.image_similarity > options.max_image_similarity;
    stats.pairs_too_similar += set.too_similar;
    stats.correspondences += set.matches.size();
    pairs.push_back(std::move(set));
  }
  std::sort(pairs.begin(), pairs.end(), [](const ImagePairMatchSet& a, const ImagePairMatchSet& b) {
    return a.image_i != b.image_i ? a.image_i < b.image_i : a.image_j < b.image_j;
  });
  out.pairs = std::move(pairs);
  stats.pairs = out.pairs.size();
  return out;
}

}  // namespace geodesc
