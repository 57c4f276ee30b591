// The .gdf feature file reader (ParseFeatureFile).
#include "features/feature_file.h"
#include "fuzz_support.h"

namespace {
void Parse(const uint8_t* data, size_t size) {
  try {
    geodesc::FeatureSet f = geodesc::ParseFeatureFile(data, size, "fuzz.gdf");
    if (f.size() > 0) (void)geodesc::FloatDescriptors(f);  // what matching does next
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
