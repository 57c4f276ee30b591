// The prepared dataset's index.bin reader (ParseSceneIndex).
#include "dataset/scene_dataset.h"
#include "fuzz_support.h"

namespace {
void Parse(const uint8_t* data, size_t size) {
  try {
    geodesc::SceneDataset s = geodesc::ParseSceneIndex(data, size, "fuzz/index.bin");
    (void)s.num_points();
  } catch (const geodesc::Error&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Parse(data, size);
  std::vector<uint8_t> sealed = geodesc::fuzz::WithTrailingChecksum(data, size);
  if (!sealed.empty()) Parse(sealed.data(), sealed.size());
  return 0;
}
