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

}  // namespace
}  // namespace geodesc
