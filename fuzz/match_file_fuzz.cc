// The .gdmatches reader (ParseMatchFile): one shard's matches, for colmap-merge.
#include "fuzz_support.h"
#include "matching/match_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return geodesc::fuzz::ParseAsIsAndSealed(data, size, [](const uint8_t* d, size_t n) {
    (void)geodesc::ParseMatchFile(d, n, "fuzz.gdmatches");
  });
}
