#include "matching/matcher.h"

#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "util/error.h"

namespace geodesc {

void MatchOptions::Check() const {
  geodesc::Check(std::isfinite(ratio), "ratio must be finite");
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

}  // namespace

NeighbourTable TwoNearestNeighbours(const cv::Mat& a, const cv::Mat& b, int block_size) {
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
        s.topLeftCorner(ni, nj).noalias() = A.middleRows(i0, ni) * B.middleRows(j0, nj).transpose();
        for (int i = 0; i < ni; ++i) {
          const int gi = i0 + i;
          const float ai = an[gi];
          const float* row = s.data() + static_cast<size_t>(i) * block_size;
          float d1 = t.a_d1[gi], d2 = t.a_d2[gi];
          int32_t n1 = t.a_nn1[gi], n2 = t.a_nn2[gi];
          for (int j = 0; j < nj; ++j) {
            const int gj = j0 + j;
            const float d = std::max(ai + bn[gj] - 2.0f * row[j], 0.0f);
            if (d < d2) Offer(d, gj, &d1, &n1, &d2, &n2);
            if (d < td2[gj]) Offer(d, gi, &td1[gj], &tn1[gj], &td2[gj], &tn2[gj]);
          }
          t.a_d1[gi] = d1; t.a_d2[gi] = d2; t.a_nn1[gi] = n1; t.a_nn2[gi] = n2;
        }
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
  return MatchFromTable(TwoNearestNeighbours(a, b, options.block_size), options);
}

}  // namespace geodesc
