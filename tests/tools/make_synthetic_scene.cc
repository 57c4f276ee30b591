// Writes the synthetic room-corner scene (tests/support/synthetic_scene.h) as
// PNG images into a directory: small, reproducible input for scripts such as
// scripts/kill_tests.sh that need a scene without real data.
//
//   make_synthetic_scene OUT_DIR [NUM_VIEWS] [WIDTH HEIGHT]
#include <cstdlib>
#include <iostream>

#include "support/synthetic_scene.h"

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3 && argc != 5) {
    std::cerr << "usage: make_synthetic_scene OUT_DIR [NUM_VIEWS] [WIDTH HEIGHT]\n";
    return 2;
  }
  geodesc::testing::SyntheticSceneOptions options;
  if (argc >= 3) options.num_views = std::atoi(argv[2]);
  if (argc == 5) {
    options.width = std::atoi(argv[3]);
    options.height = std::atoi(argv[4]);
  }
  try {
    geodesc::testing::WriteSceneImages(geodesc::testing::RenderRoomCorner(options), argv[1]);
  } catch (const std::exception& e) {
    std::cerr << "make_synthetic_scene: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
