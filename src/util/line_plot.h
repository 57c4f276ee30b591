// Minimal line charts as PNG (training curves, benchmark curves), drawn with
// OpenCV so that no plotting stack is needed.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace geodesc {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  int width = 900, height = 500;
  bool log_y = false;
};

// A tick label for value v on a linear axis whose ticks are step apart: as many
// decimals as two significant digits of the step need, so neighbouring ticks never
// print alike (99.25 / 99.30, not 99.3 twice). step <= 0 (log axes) keeps three
// significant digits; whole numbers up to a million print as they are (1000, not
// 1e+03), very large or small values in exponent form.
std::string FormatTick(double v, double step);

cv::Mat DrawLinePlot(const std::vector<PlotSeries>& series, const PlotOptions& options);

// Several plots stacked vertically in one image.
cv::Mat StackPlots(const std::vector<cv::Mat>& plots);

}  // namespace geodesc
