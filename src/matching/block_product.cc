// The baseline variant (the build's own flags) and the run-time choice.
#define GEODESC_EIGEN geodesc_eigen_sse
#define BLOCK_PRODUCT_NAME BlockProductSse
#include "matching/block_product.h"
#include "matching/block_product_kernel.inc"

namespace geodesc {

BlockProductFn BlockProductFor(const CpuFeatures& cpu, const char** name) {
  const char* chosen = "sse";
  BlockProductFn f = BlockProductSse;
  if (cpu.avx512f && cpu.avx512bw && cpu.avx512dq && cpu.avx512vl && cpu.fma) {
    chosen = "avx512";
    f = BlockProductAvx512;
  } else if (cpu.avx2 && cpu.fma) {
    chosen = "avx2";
    f = BlockProductAvx2;
  }
  if (name) *name = chosen;
  return f;
}

}  // namespace geodesc
