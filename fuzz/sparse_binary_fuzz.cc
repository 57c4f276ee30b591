// COLMAP sparse model reader, binary format: the input is cameras.bin,
// images.bin and points3D.bin joined by kPartSeparator.
#include "sparse_model_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  geodesc::fuzz::FuzzSparseModel(data, size, geodesc::colmap::ModelFormat::kBinary);
  return 0;
}
