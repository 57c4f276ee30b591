// COLMAP sparse model reader, text format: the input is cameras.txt,
// images.txt and points3D.txt joined by kPartSeparator.
#include "sparse_model_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  geodesc::fuzz::FuzzSparseModel(data, size, geodesc::colmap::ModelFormat::kText);
  return 0;
}
