// The .gdf feature file reader (ParseFeatureFile).
#include "features/feature_file.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return geodesc::fuzz::ParseAsIsAndSealed(data, size, [](const uint8_t* d, size_t n) {
    geodesc::FeatureSet f = geodesc::ParseFeatureFile(d, n, "fuzz.gdf");
    if (f.size() > 0) (void)geodesc::FloatDescriptors(f);  // what matching does next
  });
}
