// The dominant gradient orientation of a square patch, as SIFT assigns it
// (Lowe 2004, section 5): a 36-bin histogram of gradient directions weighted
// by magnitude and a Gaussian of 1.5x the region's sigma, smoothed, with the
// peak interpolated by a parabola. The HPatches release cuts its patches in
// this canonical orientation; `hpatches-make --oriented` does the same.
#pragma once

#include <opencv2/core.hpp>

namespace geodesc {

// `patch`: CV_8U, square, with the region's centre at its centre and its
// sigma `sigma_px` patch pixels. Returns the angle in radians, in (-pi, pi],
// of the dominant gradient direction, measured from +x towards +y (image
// axes: y down). A patch without gradient returns 0.
double DominantGradientOrientation(const cv::Mat& patch, double sigma_px);

}  // namespace geodesc
