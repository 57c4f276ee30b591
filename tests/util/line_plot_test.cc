#include "util/line_plot.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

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

// Five ticks across an axis from lo to hi, as DrawLinePlot sets them.
std::vector<std::string> Ticks(double lo, double hi) {
  std::vector<std::string> labels;
  for (int k = 0; k <= 4; ++k) labels.push_back(FormatTick(lo + (hi - lo) * k / 4.0, (hi - lo) / 4.0));
  return labels;
}

TEST(LinePlot, NeighbouringTicksNeverPrintAlike) {
  // A validation top-1 axis of a few hundredths (curves.png read "99.3" twice),
  // a loss near 0.001, steps, and a wide axis in millions.
  for (auto [lo, hi] : std::vector<std::pair<double, double>>{
           {99.28, 99.43}, {0.001, 0.00104}, {0, 7500}, {-0.05, 1.05}, {1.2e6, 1.3e6}, {0.9712, 0.9713}}) {
    const std::vector<std::string> t = Ticks(lo, hi);
    for (int k = 1; k < 5; ++k) EXPECT_NE(t[k], t[k - 1]) << lo << ".." << hi << ": " << t[k];
  }
}

TEST(LinePlot, TickLabelsAreNoLongerThanTheStepNeeds) {
  EXPECT_EQ(Ticks(0, 7500), (std::vector<std::string>{"0", "1875", "3750", "5625", "7500"}));
  EXPECT_EQ(Ticks(0, 1), (std::vector<std::string>{"0.00", "0.25", "0.50", "0.75", "1.00"}));
  EXPECT_EQ(FormatTick(99.325, 0.0375), "99.325");
  // A tick that is zero up to rounding, not "-0.00" or "1e-17".
  EXPECT_EQ(FormatTick(-1e-17, 0.25), "0.00");
  // Log axes (step 0) keep the old significant-digit labels.
  EXPECT_EQ(FormatTick(1000, 0), "1000");
  EXPECT_EQ(FormatTick(0.001, 0), "0.001");
}

}  // namespace
}  // namespace geodesc
