// Ground-truth homography files (OpenCV XML/YAML or plain 3x3 text).
#include "fuzz_support.h"
#include "matching/homography_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    cv::Mat H = geodesc::ParseHomography(std::string(reinterpret_cast<const char*>(data), size), "fuzz.xml");
    (void)geodesc::ApplyHomography(H, 10, 20);
  } catch (const geodesc::Error&) {
  }
  return 0;
}
