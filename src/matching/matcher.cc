#include "matching/matcher.h"

#include <omp.h>

#include <immintrin.h>
// GCC 12 reports the deliberately undefined pass-through operand inside its own
// AVX-512 intrinsics (_mm512_undefined_*) as maybe-uninitialized.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "features/feature_set.h"
#include "matching/block_product.h"
#include "util/cpu_features.h"
#include "util/error.h"

namespace geodesc {

void MatchOptions::Check() const {
  // 0 is the library's "off"; what a user asks for is read by RatioTestOptions (matching/pair_matcher.h).
  geodesc::Check(ratio == 0 || (ratio > 0 && ratio < 1),
                 "matching ratio must be in (0, 1), or 0 for no ratio test (got " + std::to_string(ratio) + ")");
  geodesc::Check(block_size >= 16, "matching block size must be >= 16");
}

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMap = Eigen::Map<const RowMatrix>;

inline void Offer(float d, int32_t j, float* d1, int32_t* n1, float* d2, int32_t* n2) {
  if (d < *d1) {
    *d2 = *d1; *n2 = *n1; *d1 = d; *n1 = j;
  } else if (d < *d2) {
    *d2 = d; *n2 = j;
  }
}

// Top-2 updates from one block of dot products s (ni x nj, row stride ld)
// between A rows i0.. and B rows j0..: squared distance d = |a|^2 + |b|^2 - 2 a.b
// is offered to the row's neighbours (table t) and to the column's (the
// calling thread's c* arrays).
void ScanBlockScalar(const float* s, int ld, int i0, int ni, int j0, int nj, const float* an, const float* bn,
                     NeighbourTable* t, float* td1, float* td2, int32_t* tn1, int32_t* tn2) {
  for (int i = 0; i < ni; ++i) {
    const int gi = i0 + i;
    const float ai = an[gi];
    const float* row = s + static_cast<size_t>(i) * ld;
    float d1 = t->a_d1[gi], d2 = t->a_d2[gi];
    int32_t n1 = t->a_nn1[gi], n2 = t->a_nn2[gi];
    for (int j = 0; j < nj; ++j) {
      const int gj = j0 + j;
      const float d = std::max(ai + bn[gj] - 2.0f * row[j], 0.0f);
      if (d < d2) Offer(d, gj, &d1, &n1, &d2, &n2);
      if (d < td2[gj]) Offer(d, gi, &td1[gj], &tn1[gj], &td2[gj], &tn2[gj]);
    }
    t->a_d1[gi] = d1; t->a_d2[gi] = d2; t->a_nn1[gi] = n1; t->a_nn2[gi] = n2;
  }
}

// Top-2 of 16 lanes at once: (v1, n1) the best, (v2, n2) the second, per lane.
struct Lanes {
  __m512 v1, v2;
  __m512i n1, n2;
};

GEODESC_TARGET_AVX512 inline void OfferLanes(__m512 d, __m512i idx, Lanes* l) {
  const __mmask16 m1 = _mm512_cmp_ps_mask(d, l->v1, _CMP_LT_OQ);
  const __mmask16 m2 = _mm512_cmp_ps_mask(d, l->v2, _CMP_LT_OQ);
  l->v2 = _mm512_mask_mov_ps(_mm512_mask_mov_ps(l->v2, m2, d), m1, l->v1);
  l->n2 = _mm512_mask_mov_epi32(_mm512_mask_mov_epi32(l->n2, m2, idx), m1, l->n1);
  l->v1 = _mm512_mask_mov_ps(l->v1, m1, d);
  l->n1 = _mm512_mask_mov_epi32(l->n1, m1, idx);
}

// R rows at a time: the column state is loaded and stored once per R rows; each
// row keeps a per-lane top-2 over the block's columns in registers, reduced to
// its true top-2 at the end (the best two of a row are among the lanes' best two).
template <int R>
GEODESC_TARGET_AVX512 void ScanRows(const float* s, int ld, int gi0, int j0, int nj, const float* an, const float* bn,
              NeighbourTable* t, float* td1, float* td2, int32_t* tn1, int32_t* tn2) {
  const __m512 inf = _mm512_set1_ps(std::numeric_limits<float>::infinity());
  const __m512 zero = _mm512_setzero_ps(), two = _mm512_set1_ps(2.0f);
  const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  Lanes row[R];
  __m512 a[R];
  for (int r = 0; r < R; ++r) {
    row[r] = {inf, inf, _mm512_set1_epi32(-1), _mm512_set1_epi32(-1)};
    a[r] = _mm512_set1_ps(an[gi0 + r]);
  }
  for (int j = 0; j < nj; j += 16) {
    const int gj = j0 + j;
    const __mmask16 valid = nj - j >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << (nj - j)) - 1);
    const __m512 b = _mm512_maskz_loadu_ps(valid, bn + gj);
    const __m512i jdx = _mm512_add_epi32(_mm512_set1_epi32(gj), iota);
    Lanes col{_mm512_mask_loadu_ps(inf, valid, td1 + gj), _mm512_mask_loadu_ps(inf, valid, td2 + gj),
              _mm512_maskz_loadu_epi32(valid, tn1 + gj), _mm512_maskz_loadu_epi32(valid, tn2 + gj)};
    for (int r = 0; r < R; ++r) {
      const __m512 dot = _mm512_maskz_loadu_ps(valid, s + static_cast<size_t>(r) * ld + j);
      __m512 d = _mm512_max_ps(_mm512_fnmadd_ps(two, dot, _mm512_add_ps(a[r], b)), zero);
      d = _mm512_mask_mov_ps(inf, valid, d);  // lanes past the block: never offered
      OfferLanes(d, jdx, &row[r]);
      OfferLanes(d, _mm512_set1_epi32(gi0 + r), &col);
    }
    _mm512_mask_storeu_ps(td1 + gj, valid, col.v1);
    _mm512_mask_storeu_ps(td2 + gj, valid, col.v2);
    _mm512_mask_storeu_epi32(tn1 + gj, valid, col.n1);
    _mm512_mask_storeu_epi32(tn2 + gj, valid, col.n2);
  }
  for (int r = 0; r < R; ++r) {
    const int gi = gi0 + r;
    alignas(64) float v1[16], v2[16];
    alignas(64) int32_t n1[16], n2[16];
    _mm512_store_ps(v1, row[r].v1); _mm512_store_ps(v2, row[r].v2);
    _mm512_store_epi32(n1, row[r].n1); _mm512_store_epi32(n2, row[r].n2);
    float d1 = t->a_d1[gi], d2 = t->a_d2[gi];
    int32_t m1 = t->a_nn1[gi], m2 = t->a_nn2[gi];
    for (int l = 0; l < 16; ++l) {
      if (v1[l] < d2) Offer(v1[l], n1[l], &d1, &m1, &d2, &m2);
      if (v2[l] < d2) Offer(v2[l], n2[l], &d1, &m1, &d2, &m2);
    }
    t->a_d1[gi] = d1; t->a_d2[gi] = d2; t->a_nn1[gi] = m1; t->a_nn2[gi] = m2;
  }
}

GEODESC_TARGET_AVX512 void ScanBlockAvx512(const float* s, int ld, int i0, int ni, int j0, int nj, const float* an,
                                           const float* bn, NeighbourTable* t, float* td1, float* td2, int32_t* tn1,
                                           int32_t* tn2) {
  int i = 0;
  for (; i + 4 <= ni; i += 4) {
    ScanRows<4>(s + static_cast<size_t>(i) * ld, ld, i0 + i, j0, nj, an, bn, t, td1, td2, tn1, tn2);
  }
  for (; i < ni; ++i) ScanRows<1>(s + static_cast<size_t>(i) * ld, ld, i0 + i, j0, nj, an, bn, t, td1, td2, tn1, tn2);
}

}  // namespace

NeighbourTable TwoNearestNeighbours(const cv::Mat& a, const cv::Mat& b, int block_size, bool simd) {
  Check(a.type() == CV_32F && b.type() == CV_32F, "matching needs float32 descriptors");
  Check(a.empty() || b.empty() || a.cols == b.cols, "descriptor dimensions differ");
  const int na = a.rows, nb = b.rows;
  const float inf = std::numeric_limits<float>::infinity();
  NeighbourTable t;
  t.a_nn1.assign(na, -1); t.a_nn2.assign(na, -1); t.a_d1.assign(na, inf); t.a_d2.assign(na, inf);
  t.b_nn1.assign(nb, -1); t.b_nn2.assign(nb, -1); t.b_d1.assign(nb, inf); t.b_d2.assign(nb, inf);
  if (na == 0 || nb == 0) return t;
  cv::Mat ac = a.isContinuous() ? a : a.clone(), bc = b.isContinuous() ? b : b.clone();
  const int dim = a.cols;
  ConstMap A(ac.ptr<float>(), na, dim), B(bc.ptr<float>(), nb, dim);
  Eigen::VectorXf an = A.rowwise().squaredNorm(), bn = B.rowwise().squaredNorm();
  const int blocks_a = (na + block_size - 1) / block_size;
  const auto scan = simd && HasAvx512Kernels(HostCpu()) ? ScanBlockAvx512 : ScanBlockScalar;
  const BlockProductFn product = BlockProductFor(HostCpu());
  const float *pa = ac.ptr<float>(), *pb = bc.ptr<float>();
  const int threads = omp_get_max_threads();
  // Column (B-side) top-2 per thread, merged at the end.
  std::vector<std::vector<float>> cd1(threads, std::vector<float>(nb, inf)), cd2 = cd1;
  std::vector<std::vector<int32_t>> cn1(threads, std::vector<int32_t>(nb, -1)), cn2 = cn1;
#pragma omp parallel
  {
    const int tid = omp_get_thread_num();
    RowMatrix s(block_size, block_size);
    float* td1 = cd1[tid].data(); float* td2 = cd2[tid].data();
    int32_t* tn1 = cn1[tid].data(); int32_t* tn2 = cn2[tid].data();
#pragma omp for schedule(dynamic)
    for (int ib = 0; ib < blocks_a; ++ib) {
      const int i0 = ib * block_size, ni = std::min(block_size, na - i0);
      for (int j0 = 0; j0 < nb; j0 += block_size) {
        const int nj = std::min(block_size, nb - j0);
        product(pa + static_cast<size_t>(i0) * dim, pb + static_cast<size_t>(j0) * dim, ni, nj, dim, s.data(),
                block_size);
        scan(s.data(), block_size, i0, ni, j0, nj, an.data(), bn.data(), &t, td1, td2, tn1, tn2);
      }
    }
  }
  for (int th = 0; th < threads; ++th) {
    for (int j = 0; j < nb; ++j) {
      if (cn1[th][j] >= 0) Offer(cd1[th][j], cn1[th][j], &t.b_d1[j], &t.b_nn1[j], &t.b_d2[j], &t.b_nn2[j]);
      if (cn2[th][j] >= 0) Offer(cd2[th][j], cn2[th][j], &t.b_d1[j], &t.b_nn1[j], &t.b_d2[j], &t.b_nn2[j]);
    }
  }
  return t;
}

std::vector<Match> MatchFromTable(const NeighbourTable& t, const MatchOptions& options) {
  options.Check();
  const bool use_ratio = options.ratio > 0 && options.ratio < 1;
  const float r2 = options.ratio * options.ratio;  // ratio on squared distances
  std::vector<Match> matches;
  for (size_t i = 0; i < t.a_nn1.size(); ++i) {
    const int32_t j = t.a_nn1[i];
    if (j < 0) continue;
    if (options.mutual && t.b_nn1[static_cast<size_t>(j)] != static_cast<int32_t>(i)) continue;
    // With a single candidate there is no second neighbour: the ratio test passes.
    if (use_ratio && t.a_nn2[i] >= 0 && t.a_d1[i] > r2 * t.a_d2[i]) continue;
    matches.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(j), std::sqrt(t.a_d1[i])});
  }
  return matches;
}

std::vector<Match> MatchDescriptors(const cv::Mat& a, const cv::Mat& b, const MatchOptions& options) {
  options.Check();
  CheckFiniteDescriptors(a, "first descriptor set");
  CheckFiniteDescriptors(b, "second descriptor set");
  if (options.neighbour_search) return MatchFromTable(options.neighbour_search(a, b), options);
  return MatchFromTable(TwoNearestNeighbours(a, b, options.block_size), options);
}

}  // namespace geodesc

namespace geodesc {

double BlockedProductChecksum(const cv::Mat& a, const cv::Mat& b, int block_size, BlockProductFn chosen) {
  Check(a.type() == CV_32F && b.type() == CV_32F && a.cols == b.cols, "product needs float32 rows of one size");
  cv::Mat ac = a.isContinuous() ? a : a.clone(), bc = b.isContinuous() ? b : b.clone();
  const int na = a.rows, nb = b.rows, dim = a.cols, blocks_a = (na + block_size - 1) / block_size;
  const BlockProductFn product = chosen ? chosen : BlockProductFor(HostCpu());
  const float *pa = ac.ptr<float>(), *pb = bc.ptr<float>();
  double sum = 0;
#pragma omp parallel reduction(+ : sum)
  {
    RowMatrix s(block_size, block_size);
#pragma omp for schedule(dynamic)
    for (int ib = 0; ib < blocks_a; ++ib) {
      const int i0 = ib * block_size, ni = std::min(block_size, na - i0);
      for (int j0 = 0; j0 < nb; j0 += block_size) {
        const int nj = std::min(block_size, nb - j0);
        product(pa + static_cast<size_t>(i0) * dim, pb + static_cast<size_t>(j0) * dim, ni, nj, dim, s.data(),
                block_size);
        sum += s(0, 0);
      }
    }
  }
  return sum;
}

}  // namespace geodesc
