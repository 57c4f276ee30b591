#include "colmap/pair_graph.h"

#include <algorithm>
#include <map>
#include <numeric>

#include "colmap/database.h"

namespace geodesc::colmap {

namespace {

// Union-find over image indices.
struct Parts {
  explicit Parts(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  size_t Find(size_t i) { return parent[i] == i ? i : parent[i] = Find(parent[i]); }
  void Join(size_t a, size_t b) { parent[Find(a)] = Find(b); }
  std::vector<size_t> parent;
};

}  // namespace

VerifiedPairGraph ReadVerifiedPairGraph(const std::string& database, int min_inliers) {
  Database db = Database::Open(database, /*read_only=*/true);
  VerifiedPairGraph g;
  std::map<uint32_t, size_t> index;
  for (const DatabaseImage& image : db.ReadImages()) {
    index[image.image_id] = g.images.size();
    g.images.push_back(image.name);
  }
  Parts parts(g.images.size());
  std::vector<bool> paired(g.images.size(), false);
  for (const ImagePairInfo& p : db.ListTwoViewGeometries()) {
    if (p.num_matches < min_inliers || p.config == kUndefined || p.config == kDegenerate) continue;
    const auto a = index.find(p.image_id1), b = index.find(p.image_id2);
    if (a == index.end() || b == index.end()) continue;
    ++g.verified_pairs;
    parts.Join(a->second, b->second);
    paired[a->second] = paired[b->second] = true;
  }
  std::map<size_t, std::vector<std::string>> by_root;
  for (size_t i = 0; i < g.images.size(); ++i) {
    if (paired[i]) by_root[parts.Find(i)].push_back(g.images[i]);
    else g.isolated.push_back(g.images[i]);
  }
  for (auto& [root, names] : by_root) {
    std::sort(names.begin(), names.end());
    g.parts.push_back(std::move(names));
  }
  std::stable_sort(g.parts.begin(), g.parts.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  std::sort(g.isolated.begin(), g.isolated.end());
  return g;
}

int MinModelSizeFor(const VerifiedPairGraph& graph) {
  for (const auto& part : graph.parts)
    if (part.size() >= 3) return 3;
  return 0;
}

}  // namespace geodesc::colmap
