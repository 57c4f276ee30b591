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

cv::Mat DrawLinePlot(const std::vector<PlotSeries>& series, const PlotOptions& options);

// Several plots stacked vertically in one image.
cv::Mat StackPlots(const std::vector<cv::Mat>& plots);

}  // namespace geodesc
