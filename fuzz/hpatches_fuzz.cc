// HPatches inputs: a descriptor CSV (ReadDescriptorCsv) and a sequence's patch
// stacks (ReadHPatchesSequence: every one of the 16 PNGs is the second part).
#include <filesystem>

#include "evaluation/hpatches_csv.h"
#include "evaluation/hpatches_dataset.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  const std::vector<std::string> parts = geodesc::fuzz::SplitParts(data, size, 2);
  const std::string dir = geodesc::fuzz::ScratchDir();
  const std::string csv = dir + "/descriptors.csv";
  geodesc::fuzz::WriteBytes(csv, reinterpret_cast<const uint8_t*>(parts[0].data()), parts[0].size());
  try {
    cv::Mat d = geodesc::ReadDescriptorCsv(csv);
    (void)cv::sum(d);
  } catch (const geodesc::Error&) {
  }
  const std::string seq = dir + "/i_fuzz";
  fs::create_directories(seq);
  for (const std::string& type : geodesc::HPatchesImageTypes())
    geodesc::fuzz::WriteBytes(seq + "/" + type + ".png", reinterpret_cast<const uint8_t*>(parts[1].data()),
                              parts[1].size());
  try {
    geodesc::HPatchesSequence s = geodesc::ReadHPatchesSequence(seq);
    (void)s.size();
  } catch (const geodesc::Error&) {
  }
  return 0;
}
