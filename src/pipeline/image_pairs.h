// Which image pairs to match: all of them (small scenes), a sliding window
// over the sorted names (video-like sequences), or a user's list.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace geodesc {

// `scheme`: "exhaustive", "sequential:N" (each image with the next N), "auto"
// (exhaustive up to 40 images, else sequential:12), or a path to a file of
// "name1 name2" lines. Returns index pairs (i < j) into `names`.
std::vector<std::pair<int, int>> SelectImagePairs(const std::vector<std::string>& names, const std::string& scheme);

}  // namespace geodesc
