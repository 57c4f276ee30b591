#include "util/line_plot.h"

#include <gtest/gtest.h>

namespace geodesc {
namespace {

// Rightmost column holding a dark pixel within rows [r0, r1), -1 if none.
int RightmostInk(const cv::Mat& img, int r0, int r1) {
  int right = -1;
  for (int r = r0; r < r1; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      if (p[0] < 100 && p[1] < 100 && p[2] < 100) right = std::max(right, c);
    }
  return right;
}

TEST(LinePlot, LongTitlesAndLabelsStayInsideTheImage) {
  PlotSeries s{std::string(60, 'W'), {0, 1, 2}, {0, 1, 4}};
  PlotOptions o;
  o.title = std::string(150, 'W');
  o.width = 600;
  o.height = 300;
  cv::Mat img = DrawLinePlot({s}, o);
  ASSERT_EQ(img.size(), cv::Size(600, 300));
  ASSERT_EQ(img.type(), CV_8UC3);
  const int title = RightmostInk(img, 0, 30);
  EXPECT_GT(title, 400);   // still set across the image
  EXPECT_LT(title, 598);   // but not cut at its edge
  EXPECT_LT(RightmostInk(img, 30, 60), 598);  // the legend line
}

// Pixels of the first series' colour (BGR 200, 90, 30) in a region.
int FirstSeriesPixels(const cv::Mat& img, const cv::Rect& region) {
  int n = 0;
  for (int r = region.y; r < region.y + region.height; ++r)
    for (int c = region.x; c < region.x + region.width; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      n += (std::abs(p[0] - 200) < 40 && std::abs(p[1] - 90) < 40 && std::abs(p[2] - 30) < 40) ? 1 : 0;
    }
  return n;
}

// Curves along the top and the bottom of the plot (validation accuracy near 1,
// FPR near 0): the legend must not be drawn over either of them.
TEST(LinePlot, LegendAvoidsTheCurves) {
  PlotSeries high{"a series with a long label, along the top", {0, 1, 2, 3}, {0.97, 0.98, 0.985, 0.99}};
  PlotSeries low{"another series with a long label, along the bottom", {0, 1, 2, 3}, {0.0, 0.001, 0.0, 0.0}};
  PlotOptions o;
  cv::Mat img = DrawLinePlot({high, low}, o);
  // The right end of the top curve (the plot area is x 70..880, y 36..450).
  EXPECT_GT(FirstSeriesPixels(img, cv::Rect(800, 36, 75, 60)), 20);
}

}  // namespace
}  // namespace geodesc
