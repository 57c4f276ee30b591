// Compiled with -mavx2 -mfma (CMakeLists.txt).
#define GEODESC_EIGEN geodesc_eigen_avx2
#define BLOCK_PRODUCT_NAME BlockProductAvx2
#include "matching/block_product.h"
#include "matching/block_product_kernel.inc"
