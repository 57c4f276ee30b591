// The prepared dataset's index.bin reader (ParseSceneIndex).
#include "dataset/scene_dataset.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return geodesc::fuzz::ParseAsIsAndSealed(data, size, [](const uint8_t* d, size_t n) {
    geodesc::SceneDataset s = geodesc::ParseSceneIndex(d, n, "fuzz/index.bin");
    (void)s.num_points();
  });
}
