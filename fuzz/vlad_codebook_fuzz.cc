// The VLAD codebook reader (ParseVladCodebook), for retrieval pairs.
#include "fuzz_support.h"
#include "retrieval/vlad.h"

namespace {
void Parse(const uint8_t* data, size_t size) {
  try {
    (void)geodesc::ParseVladCodebook(data, size, "fuzz.gdv");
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
