// Image decoding as geodesc calls it (DecodeGrayImage: cv::imdecode of any
// format OpenCV reads, conversion to 8-bit grey, size check). OpenCV and the
// codecs are not instrumented: coverage guidance stops at our code, so this
// target finds crashes and sanitizer reports in our layer and hard crashes
// (or huge allocations) inside the codecs.
#include "fuzz_support.h"
#include "image/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    cv::Mat gray = geodesc::DecodeGrayImage(std::vector<uint8_t>(data, data + size), "fuzz.png");
    (void)gray;
  } catch (const geodesc::Error&) {
  }
  return 0;
}
