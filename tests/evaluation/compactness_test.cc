#include "evaluation/compactness.h"

#include <gtest/gtest.h>

#include <random>

#include "support/error_of.h"

namespace geodesc {
namespace {

// Independent coordinates with standard deviations `sigma`: the PCA
// eigenvalues are the variances, up to sampling noise.
cv::Mat Gaussian(const std::vector<double>& sigma, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  cv::Mat m(n, static_cast<int>(sigma.size()), CV_32F);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < m.cols; ++c) m.at<float>(r, c) = static_cast<float>(3.0 + sigma[c] * g(rng));
  return m;
}

TEST(Compactness, EigenvaluesAreTheVariancesLargestFirst) {
  const std::vector<double> sigma = {0.5, 2.0, 1.0, 0.1};
  std::vector<double> ev = ExplainedVariance(Gaussian(sigma, 200000, 1));
  ASSERT_EQ(ev.size(), 4u);
  EXPECT_NEAR(ev[0], 4.0, 0.05);
  EXPECT_NEAR(ev[1], 1.0, 0.015);
  EXPECT_NEAR(ev[2], 0.25, 0.004);
  EXPECT_NEAR(ev[3], 0.01, 0.0003);
}

TEST(Compactness, CompactDimByHand) {
  // Shares: 0.4, 0.7, 0.9, 1.0.
  const std::vector<double> ev = {4, 3, 2, 1};
  const std::vector<double> share = CumulativeShare(ev);
  EXPECT_DOUBLE_EQ(share[1], 0.7);
  EXPECT_EQ(CompactDim(ev, 0.9), 3);
  EXPECT_EQ(CompactDim(ev, 0.91), 4);
  EXPECT_EQ(CompactDim(ev, 0.4), 1);
  // Equal variance in all of D dimensions needs ceil(t * D) of them.
  EXPECT_EQ(CompactDim(std::vector<double>(128, 1.0), 0.9), 116);
}

TEST(Compactness, RotationDoesNotChangeIt) {
  // A random rotation of correlated data has the same spectrum.
  cv::Mat x = Gaussian({3, 1, 0.3}, 50000, 2);
  cv::Mat q;
  cv::Mat rnd(3, 3, CV_32F);
  cv::randn(rnd, 0, 1);
  cv::SVD svd(rnd);
  q = svd.u;
  cv::Mat y = x * q;
  std::vector<double> a = ExplainedVariance(x), b = ExplainedVariance(y);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-3 * a[0]);
}

TEST(Compactness, Errors) {
  EXPECT_NE(testing::ErrorOf([] { ExplainedVariance(cv::Mat(1, 4, CV_32F)); }).find("at least two"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([] { CompactDim({1, 1}, 1.5); }).find("threshold"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
