// The verified pair graph of a COLMAP database: images joined where their
// two-view geometry has enough inlier matches for the mapper to use. Its
// connected parts are the subjects a folder can give models of; an image
// without a verified partner cannot be registered at all.
#pragma once

#include <string>
#include <vector>

namespace geodesc::colmap {

struct VerifiedPairGraph {
  std::vector<std::string> images;  // every image of the database, by id
  size_t verified_pairs = 0;
  // Connected parts of two or more images (names sorted), largest first.
  std::vector<std::vector<std::string>> parts;
  std::vector<std::string> isolated;  // images without a verified partner
};

// `min_inliers`: the mapper's Mapper.min_num_matches (15), below which it ignores a pair.
VerifiedPairGraph ReadVerifiedPairGraph(const std::string& database, int min_inliers = 15);

// COLMAP's mapper discards every model of fewer than min(N, Mapper.min_model_size = 10)
// images, N counting the images with verified pairs: a subject of 3 photos beside
// another subject is lost, and so is a model that registers 9 of a folder's 10 photos
// (COLMAP's own pipeline on every 2nd photo of castle-P19; ours on every 3rd of castle-P30
// when only parts under 10 images were given 3). Where the graph has a part of 3 or more
// images this is 3, the smallest model whose cameras a third view fixes, so that every
// part keeps the model it gets even where a photo of it fails to register; 0 (COLMAP's
// default stands) where no part has 3.
constexpr int kColmapMinModelSize = 10;
int MinModelSizeFor(const VerifiedPairGraph& graph);

}  // namespace geodesc::colmap
