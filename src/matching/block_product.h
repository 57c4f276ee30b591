// The matcher's inner product of two descriptor blocks, s = a * b^T, compiled
// for three instruction sets and chosen at run time. Eigen picks its GEMM
// kernel at compile time (__AVX512F__, __AVX2__), so a portable x86-64-v2
// build would otherwise run the SSE kernel everywhere: 7x slower than the
// AVX-512 one on 10k x 10k (docs/PERFORMANCE.md).
#pragma once

#include "util/cpu_features.h"

namespace geodesc {

// a: ni x dim, b: nj x dim, both row-major and dense; s: ni x nj with row
// stride ld (>= nj). Single-threaded: the matcher threads over blocks.
using BlockProductFn = void (*)(const float* a, const float* b, int ni, int nj, int dim, float* s, int ld);

// The fastest variant `cpu` can run: "avx512" (AVX-512 F/BW/DQ/VL + FMA),
// "avx2" (AVX2 + FMA) or "sse" (the x86-64-v2 baseline).
BlockProductFn BlockProductFor(const CpuFeatures& cpu, const char** name = nullptr);

// Each variant, for tests and benchmarks; call only where the CPU has it.
void BlockProductSse(const float* a, const float* b, int ni, int nj, int dim, float* s, int ld);
void BlockProductAvx2(const float* a, const float* b, int ni, int nj, int dim, float* s, int ld);
void BlockProductAvx512(const float* a, const float* b, int ni, int nj, int dim, float* s, int ld);

}  // namespace geodesc
