#include "matching/guided_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/error.h"

namespace geodesc {

void GuidedMatchOptions::Check() const {
  geodesc::Check(max_epipolar_error_px > 0 && std::isfinite(max_epipolar_error_px),
                 "guided matching: the epipolar band must be positive");
  geodesc::Check(std::isfinite(ratio), "guided matching: ratio must be finite");
}

namespace {

struct EpipolarLine {
  double a, b, c;  // a x + b y + c = 0, with a^2 + b^2 = 1 (0 for a degenerate line)
};

EpipolarLine NormalisedLine(double a, double b, double c) {
  const double n = std::hypot(a, b);
  if (n < 1e-12) return {0, 0, std::numeric_limits<double>::infinity()};
  return {a / n, b / n, c / n};
}

// Best and second-best squared distances of each row of `rows` among the rows
// of `cols` that `consistent(i, j)` admits. The band admits about 1 % of the
// candidates, so the cheap line test goes first and only its survivors get a
// dot product (a blocked matrix product of every pair would be ~50x the work).
template <typename Consistent>
void TopTwoInBand(const cv::Mat& rows, const cv::Mat& cols, Consistent consistent, std::vector<int32_t>* nn1,
                  std::vector<float>* d1, std::vector<float>* d2) {
  const int n = rows.rows, m = cols.rows, dim = rows.cols;
  nn1->assign(static_cast<size_t>(n), -1);
  d1->assign(static_cast<size_t>(n), std::numeric_limits<float>::infinity());
  d2->assign(static_cast<size_t>(n), std::numeric_limits<float>::infinity());
#pragma omp parallel for schedule(dynamic, 64)
  for (int i = 0; i < n; ++i) {
    const float* a = rows.ptr<float>(i);
    float b1 = std::numeric_limits<float>::infinity(), b2 = b1;
    int32_t n1 = -1;
    for (int j = 0; j < m; ++j) {
      if (!consistent(i, j)) continue;
      const float* b = cols.ptr<float>(j);
      float d = 0;
      for (int k = 0; k < dim; ++k) {
        const float t = a[k] - b[k];
        d += t * t;
      }
      if (d < b1) {
        b2 = b1;
        b1 = d;
        n1 = j;
      } else if (d < b2) {
        b2 = d;
      }
    }
    (*nn1)[i] = n1;
    (*d1)[i] = b1;
    (*d2)[i] = b2;
  }
}

}  // namespace

std::vector<Match> MatchAlongEpipolarLines(const cv::Mat& a, const cv::Mat& b, const Keypoints& ka,
                                           const Keypoints& kb, const cv::Mat& fundamental,
                                           const GuidedMatchOptions& options) {
  options.Check();
  Check(a.type() == CV_32F && b.type() == CV_32F && a.cols == b.cols && a.isContinuous() && b.isContinuous(),
        "guided matching: descriptors must be continuous CV_32F rows of one dimension");
  Check(static_cast<size_t>(a.rows) == ka.size() && static_cast<size_t>(b.rows) == kb.size(),
        "guided matching: one keypoint per descriptor row required");
  Check(fundamental.rows == 3 && fundamental.cols == 3 && fundamental.type() == CV_64F,
        "guided matching: the fundamental matrix must be 3x3 CV_64F");
  std::vector<Match> matches;
  if (a.rows == 0 || b.rows == 0) return matches;
  const cv::Matx33d F(fundamental.ptr<double>());
  // l_b = F x_a is x_a's line in image b; l_a = F^T x_b is x_b's line in image a.
  std::vector<EpipolarLine> in_b(ka.size()), in_a(kb.size());
  for (size_t i = 0; i < ka.size(); ++i) {
    const cv::Vec3d l = F * cv::Vec3d(ka[i].x, ka[i].y, 1);
    in_b[i] = NormalisedLine(l[0], l[1], l[2]);
  }
  for (size_t j = 0; j < kb.size(); ++j) {
    const cv::Vec3d l = F.t() * cv::Vec3d(kb[j].x, kb[j].y, 1);
    in_a[j] = NormalisedLine(l[0], l[1], l[2]);
  }
  const double t = options.max_epipolar_error_px;
  auto consistent_ab = [&](int i, int j) {
    const EpipolarLine& lb = in_b[i];
    const EpipolarLine& la = in_a[j];
    return std::abs(lb.a * kb[j].x + lb.b * kb[j].y + lb.c) <= t &&
           std::abs(la.a * ka[i].x + la.b * ka[i].y + la.c) <= t;
  };
  std::vector<int32_t> a_nn, b_nn;
  std::vector<float> a_d1, a_d2, b_d1, b_d2;
  TopTwoInBand(a, b, consistent_ab, &a_nn, &a_d1, &a_d2);
  if (options.mutual)
    TopTwoInBand(b, a, [&](int j, int i) { return consistent_ab(i, j); }, &b_nn, &b_d1, &b_d2);
  const bool ratio_test = options.ratio > 0 && options.ratio < 1;
  const float ratio2 = options.ratio * options.ratio;  // on squared distances
  for (int i = 0; i < a.rows; ++i) {
    const int32_t j = a_nn[i];
    if (j < 0) continue;
    if (options.mutual && b_nn[j] != i) continue;
    // A lone candidate in the band (d2 infinite) passes the ratio test.
    if (ratio_test && a_d1[i] > ratio2 * a_d2[i]) continue;
    matches.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(j), std::sqrt(a_d1[i])});
  }
  return matches;
}

}  // namespace geodesc
