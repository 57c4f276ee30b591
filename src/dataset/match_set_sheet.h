// A picture of a prepared scene's training data: sample match sets, for a
// person to check that corresponding patches do show the same thing.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "dataset/scene_dataset.h"

namespace geodesc {

// Rows of (patch a | patch b) tiles, one row per randomly drawn image pair (not
// too_similar, with at least 6 correspondences), each labelled with S_patch.
// `pixels`: the scene's raw patches, records.size() x 32 x 32.
cv::Mat MatchSetSheet(const SceneDataset& scene, const std::vector<uint8_t>& pixels, std::mt19937_64& rng);

}  // namespace geodesc
