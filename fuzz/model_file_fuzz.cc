// The .gdm model file reader (ParseModelFile) and the L2-Net validation that
// every loader runs after it.
#include "fuzz_support.h"
#include "network/model_file.h"

namespace {
void ParseAndValidate(const uint8_t* data, size_t size) {
  try {
    geodesc::ModelFile m = geodesc::ParseModelFile(data, size, "fuzz.gdm");
    geodesc::ValidateL2Net(m, "fuzz.gdm");
  } catch (const geodesc::Error&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ParseAndValidate(data, size);  // as given: mostly checksum rejections
  std::vector<uint8_t> sealed = geodesc::fuzz::WithTrailingChecksum(data, size);
  if (!sealed.empty()) ParseAndValidate(sealed.data(), sealed.size());
  return 0;
}
