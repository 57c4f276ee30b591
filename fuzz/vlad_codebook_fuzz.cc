// The VLAD codebook reader (ParseVladCodebook), for retrieval pairs.
#include "fuzz_support.h"
#include "retrieval/vlad.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return geodesc::fuzz::ParseAsIsAndSealed(data, size, [](const uint8_t* d, size_t n) {
    (void)geodesc::ParseVladCodebook(d, n, "fuzz.gdv");
  });
}
