// Compiled with -mavx512f -mavx512bw -mavx512dq -mavx512vl -mavx2 -mfma (CMakeLists.txt).
// GCC 12 reports the deliberately undefined pass-through operand inside its own
// AVX-512 intrinsics (_mm512_undefined_*) as maybe-uninitialized.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#define GEODESC_EIGEN geodesc_eigen_avx512
#define BLOCK_PRODUCT_NAME BlockProductAvx512
#include "matching/block_product.h"
#include "matching/block_product_kernel.inc"
