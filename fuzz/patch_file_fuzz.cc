// The prepared dataset's patches.bin reader (PatchArray::Open, memory-mapped),
// then every patch read once as the batch sampler would.
#include <cstring>

#include "dataset/scene_dataset.h"
#include "fuzz_support.h"

namespace {
void Open(const uint8_t* data, size_t size) {
  const std::string path = geodesc::fuzz::ScratchDir() + "/patches.bin";
  geodesc::fuzz::WriteBytes(path, data, size);
  try {
    auto patches = geodesc::PatchArray::Open(path, true);
    const size_t bytes = size_t(patches->patch_size()) * patches->patch_size();
    unsigned sum = 0;
    for (size_t i = 0; i < patches->size(); ++i) sum += patches->patch(i)[bytes - 1];
    (void)sum;
  } catch (const geodesc::Error&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Open(data, size);
  if (size >= 64) {  // re-seal the pixel checksum (bytes 24..31) over the data after the header
    std::vector<uint8_t> v(data, data + size);
    const uint64_t sum = geodesc::Fnv1a64(v.data() + 64, size - 64);
    std::memcpy(v.data() + 24, &sum, 8);
    Open(v.data(), v.size());
  }
  return 0;
}
