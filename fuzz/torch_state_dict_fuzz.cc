// The legacy torch.save reader (network/torch_state_dict.h): the published
// TFeat weights come in this format from outside the project.
#include "fuzz_support.h"
#include "network/torch_state_dict.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    geodesc::ParseLegacyTorchStateDict(data, size, "fuzz.params");
  } catch (const geodesc::Error&) {
  }
  return 0;
}
