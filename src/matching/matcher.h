// Nearest-neighbour descriptor matching on a blocked matrix product: the
// distance matrix is never held in memory whole (a 10k x 10k one would be
// 400 MB); each block updates the two nearest neighbours of its rows and of its
// columns, from which the mutual check and the ratio test follow.
#pragma once

#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

namespace geodesc {

struct Match {
  uint32_t a;      // index into the first descriptor set
  uint32_t b;      // index into the second
  float distance;  // L2 distance
};

// The two nearest neighbours of every row of A among the rows of B and of
// every row of B among the rows of A (squared L2 distances).
struct NeighbourTable {
  std::vector<int32_t> a_nn1, a_nn2, b_nn1, b_nn2;
  std::vector<float> a_d1, a_d2, b_d1, b_d2;
};

// Computes the table for descriptor sets A and B (the GPU search of
// matching/torch/device_neighbours.h is one).
using NeighbourSearch = std::function<NeighbourTable(const cv::Mat& a, const cv::Mat& b)>;

struct MatchOptions {
  // Lowe's ratio test on the first set's side: d1 <= ratio * d2, ratio in
  // (0, 1); 0 switches it off. Check() refuses anything else.
  float ratio = 0.89f;
  bool mutual = true;  // keep (a, b) only if a is also b's nearest neighbour
  int block_size = 1024;
  // Empty: TwoNearestNeighbours() below, on the CPU.
  NeighbourSearch neighbour_search;
  void Check() const;
};

// A and B are N x D CV_32F. `simd`: the AVX-512 top-2 scan where the CPU has
// AVX-512F (util/cpu_features.h), else the scalar scan; both give the same table.
NeighbourTable TwoNearestNeighbours(const cv::Mat& a, const cv::Mat& b, int block_size = 1024, bool simd = true);

// Throws Error for a descriptor holding NaN or infinity (CheckFiniteDescriptors).
std::vector<Match> MatchDescriptors(const cv::Mat& a, const cv::Mat& b, const MatchOptions& options);
// The blocked products alone, without the top-2 scan (for benchmarks: the
// GEMM-only time of the same product); returns a checksum.
// `product`: a block-product variant (matching/block_product.h); null: the
// one TwoNearestNeighbours() uses on this CPU.
double BlockedProductChecksum(const cv::Mat& a, const cv::Mat& b, int block_size = 1024,
                              void (*product)(const float*, const float*, int, int, int, float*, int) = nullptr);

// The same from a precomputed table.
std::vector<Match> MatchFromTable(const NeighbourTable& table, const MatchOptions& options);

}  // namespace geodesc
