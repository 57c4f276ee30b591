#include "evaluation/compactness.h"

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "util/error.h"

namespace geodesc {

std::vector<double> ExplainedVariance(const cv::Mat& descriptors) {
  Check(descriptors.type() == CV_32F && descriptors.rows >= 2, "PCA needs at least two float descriptors");
  const int n = descriptors.rows, d = descriptors.cols;
  // Accumulate in double: 100k+ rows of unit vectors lose digits in float.
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
  Eigen::MatrixXd scatter = Eigen::MatrixXd::Zero(d, d);
  const int block = 4096;
  Eigen::MatrixXd chunk;
  for (int r0 = 0; r0 < n; r0 += block) {
    const int rows = std::min(block, n - r0);
    chunk.resize(rows, d);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < d; ++c) chunk(r, c) = descriptors.at<float>(r0 + r, c);
    mean += chunk.colwise().sum().transpose();
    scatter.selfadjointView<Eigen::Lower>().rankUpdate(chunk.transpose());
  }
  mean /= n;
  Eigen::MatrixXd cov = scatter.selfadjointView<Eigen::Lower>();
  cov = (cov - n * mean * mean.transpose()) / (n - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(cov, Eigen::EigenvaluesOnly);
  Check(solver.info() == Eigen::Success, "PCA: eigen decomposition failed");
  std::vector<double> ev(solver.eigenvalues().data(), solver.eigenvalues().data() + d);
  for (double& v : ev) v = std::max(v, 0.0);  // round-off below zero
  std::sort(ev.rbegin(), ev.rend());
  return ev;
}

std::vector<double> CumulativeShare(const std::vector<double>& ev) {
  double total = 0;
  for (double v : ev) total += v;
  std::vector<double> share(ev.size());
  double run = 0;
  for (size_t i = 0; i < ev.size(); ++i) {
    run += ev[i];
    share[i] = total > 0 ? run / total : 1.0;
  }
  return share;
}

int CompactDim(const std::vector<double>& ev, double t) {
  Check(t > 0 && t <= 1, "compact-dim threshold must be in (0, 1]");
  const std::vector<double> share = CumulativeShare(ev);
  for (size_t k = 0; k < share.size(); ++k)
    if (share[k] >= t - 1e-12) return static_cast<int>(k + 1);
  return static_cast<int>(share.size());
}

}  // namespace geodesc
