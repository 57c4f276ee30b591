// The body of every BlockProduct variant (block_product*.cc). The file that
// includes this defines BLOCK_PRODUCT_NAME and is compiled for its instruction
// set. Eigen's namespace is renamed there (GEODESC_EIGEN): otherwise the
// linker could keep this file's AVX-512 copy of an Eigen template that
// baseline code instantiates too, and run it on a CPU without AVX-512.
// scripts/zen2_check.sh checks that these objects define no weak symbol outside
// the renamed namespaces.
#define Eigen GEODESC_EIGEN
#include <Eigen/Core>
#undef Eigen

namespace geodesc {

void BLOCK_PRODUCT_NAME(const float* a, const float* b, int ni, int nj, int dim, float* s, int ld) {
  using RowMatrix = GEODESC_EIGEN::Matrix<float, GEODESC_EIGEN::Dynamic, GEODESC_EIGEN::Dynamic, GEODESC_EIGEN::RowMajor>;
  using ConstMap = GEODESC_EIGEN::Map<const RowMatrix>;
  using OutMap = GEODESC_EIGEN::Map<RowMatrix, 0, GEODESC_EIGEN::OuterStride<>>;
  ConstMap A(a, ni, dim), B(b, nj, dim);
  OutMap S(s, ni, nj, GEODESC_EIGEN::OuterStride<>(ld));
  S.noalias() = A * B.transpose();
}

}  // namespace geodesc
