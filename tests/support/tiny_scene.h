// A small prepared scene for the training tests: `tracks` points seen in
// `images` images, each observation a noisy shifted crop of one random texture
// per point; every image pair is a match set of all points, S_patch 0.1 * (t % 10).
#pragma once

#include <cstdint>
#include <string>

namespace geodesc::testing {

void WriteTinyScene(const std::string& dir, const std::string& name, int tracks, int images, uint64_t seed);

}  // namespace geodesc::testing
