// The .gdmatches reader (ParseMatchFile): one shard's matches, for colmap-merge.
#include "fuzz_support.h"
#include "matching/match_file.h"

namespace {
void Parse(const uint8_t* data, size_t size) {
  try {
    (void)geodesc::ParseMatchFile(data, size, "fuzz.gdmatches");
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
