// Compactness of a descriptor (paper §5.2): PCA of many descriptors; the
// explained variance of each principal direction, largest first, and
// Compact-Dim = the fewest directions that keep a share t of the total
// variance (the paper: t = 0.9; SIFT 56, GeoDesc 100 of 128). The paper's
// text says "increasing order", which would make the minimal k meaningless:
// the decreasing order of standard PCA is what its figures imply.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace geodesc {

// Eigenvalues of the covariance of the rows of `descriptors` (N x D CV_32F,
// N >= 2), in decreasing order.
std::vector<double> ExplainedVariance(const cv::Mat& descriptors);

// Cumulative shares: out[k-1] = share of the first k directions.
std::vector<double> CumulativeShare(const std::vector<double>& explained_variance);

// The minimal k with share >= t.
int CompactDim(const std::vector<double>& explained_variance, double t = 0.9);

}  // namespace geodesc
