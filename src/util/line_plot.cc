#include "util/line_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace geodesc {

namespace {

// Ten distinct colours (BGR): the eight Oxford sequences get one each.
const cv::Scalar kColours[] = {{200, 90, 30}, {40, 40, 220}, {40, 160, 40}, {160, 40, 160}, {0, 140, 230},
                               {120, 120, 0}, {90, 90, 90},  {0, 200, 200}, {230, 170, 90}, {60, 30, 120}};

}  // namespace

std::string FormatTick(double v, double step) {
  char buf[40];
  const double a = std::abs(v);
  if (!(step > 0)) {
    if (a >= 1000 && a < 1e6) std::snprintf(buf, sizeof(buf), "%.0f", v);
    else if (a >= 1e6 || (a < 0.01 && v != 0)) std::snprintf(buf, sizeof(buf), "%.2g", v);
    else std::snprintf(buf, sizeof(buf), "%.3g", v);
    return buf;
  }
  // Two significant digits of the step: ticks a step apart never print alike.
  if (a >= 1e6 || step < 1e-3) {
    const int digits = static_cast<int>(std::floor(std::log10(std::max(a, step))) - std::floor(std::log10(step))) + 2;
    std::snprintf(buf, sizeof(buf), "%.*g", std::clamp(digits, 2, 12), v);
    return buf;
  }
  const int decimals = std::clamp(static_cast<int>(std::ceil(-std::log10(step))) + 1, 0, 6);
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  // A tick that is zero up to rounding reads "0.00", not "-0.00".
  if (std::strtod(buf, nullptr) == 0.0) std::snprintf(buf, sizeof(buf), "%.*f", decimals, 0.0);
  return buf;
}

cv::Mat DrawLinePlot(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 20, top = 36, bottom = 50;
  const int pw = o.width - left - right, ph = o.height - top - bottom;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto ty = [&](double y) { return o.log_y ? std::log10(std::max(y, 1e-12)) : y; };
  for (const PlotSeries& s : series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]); x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, ty(s.y[i])); y1 = std::max(y1, ty(s.y[i]));
    }
  }
  if (!std::isfinite(x0)) { x0 = 0; x1 = 1; y0 = 0; y1 = 1; }
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) { y1 = y0 + 1e-3 + std::abs(y0) * 0.1; y0 -= 1e-3 + std::abs(y0) * 0.1; }
  double pad = (y1 - y0) * 0.05;
  y0 -= pad; y1 += pad;
  auto px = [&](double x) { return left + static_cast<int>((x - x0) / (x1 - x0) * pw); };
  auto py = [&](double y) { return top + ph - static_cast<int>((ty(y) - y0) / (y1 - y0) * ph); };
  cv::rectangle(img, cv::Rect(left, top, pw, ph), cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 4; ++k) {
    double yv = y0 + (y1 - y0) * k / 4.0, xv = x0 + (x1 - x0) * k / 4.0;
    int y = top + ph - ph * k / 4, x = left + pw * k / 4;
    cv::line(img, {left, y}, {left + pw, y}, cv::Scalar(225, 225, 225), 1);
    // Log axes keep significant digits (their ticks are not evenly spaced in value).
    const std::string yl = o.log_y ? FormatTick(std::pow(10.0, yv), 0) : FormatTick(yv, (y1 - y0) / 4.0);
    cv::putText(img, yl, {4, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    // x labels centred on their tick, but kept inside the picture.
    const std::string xl = FormatTick(xv, (x1 - x0) / 4.0);
    const int xw = cv::getTextSize(xl, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, nullptr).width;
    cv::putText(img, xl, {std::clamp(x - xw / 2, 2, o.width - xw - 2), top + ph + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  // The legend: as wide as its longest label (labels too long for the plot are
  // set smaller), in the corner of the plot with the fewest data points under it
  // (top-right on ties), on a white box drawn over the curves.
  int legend_width = 0;
  for (const PlotSeries& s : series)
    legend_width = std::max(legend_width, cv::getTextSize(s.label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, nullptr).width);
  const double legend_scale = 0.45 * std::min(1.0, (pw - 48.0) / std::max(legend_width, 1));
  legend_width = static_cast<int>(legend_width * legend_scale / 0.45);
  std::vector<std::vector<cv::Point>> curves;
  for (const PlotSeries& s : series) {
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (std::isfinite(s.y[i])) pts.emplace_back(px(s.x[i]), py(s.y[i]));
    curves.push_back(std::move(pts));
  }
  const int box_w = std::min(pw - 8, legend_width + 40), box_h = 18 * static_cast<int>(series.size()) + 6;
  const int x_right = std::max(left + 4, left + pw - box_w - 4), x_left = left + 4;
  const int y_top = top + 4, y_bottom = std::max(top + 4, top + ph - box_h - 4);
  const int y_middle = (y_top + y_bottom) / 2;
  // Candidates in order of preference; the score is the number of curve
  // segments crossing the box (vertices alone miss lines between sparse points).
  cv::Rect legend(x_right, y_top, box_w, box_h);
  size_t fewest = std::numeric_limits<size_t>::max();
  for (int y : {y_top, y_bottom, y_middle}) {
    for (int x : {x_right, x_left}) {
      const cv::Rect r(x, y, box_w, box_h);
      size_t crossing = 0;
      for (const auto& pts : curves) {
        for (size_t i = 0; i < pts.size(); ++i) {
          cv::Point a = pts[i], b = i + 1 < pts.size() ? pts[i + 1] : pts[i];
          crossing += cv::clipLine(r, a, b) ? 1 : 0;
        }
      }
      if (crossing < fewest) {
        fewest = crossing;
        legend = r;
      }
    }
  }
  for (size_t si = 0; si < series.size(); ++si) {
    const cv::Scalar colour = kColours[si % (sizeof(kColours) / sizeof(kColours[0]))];
    const std::vector<cv::Point>& pts = curves[si];
    if (pts.size() == 1) cv::circle(img, pts[0], 3, colour, cv::FILLED);
    if (pts.size() > 1) cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
  }
  if (!series.empty()) {
    cv::rectangle(img, legend, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(img, legend, cv::Scalar(200, 200, 200), 1);
  }
  for (size_t si = 0; si < series.size(); ++si) {
    const cv::Scalar colour = kColours[si % (sizeof(kColours) / sizeof(kColours[0]))];
    const int lx = legend.x + 6, ly = legend.y + 16 + 18 * static_cast<int>(si);
    cv::line(img, {lx, ly - 4}, {lx + 25, ly - 4}, colour, 2);
    cv::putText(img, series[si].label, {lx + 30, ly}, cv::FONT_HERSHEY_SIMPLEX, legend_scale, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  // A title wider than the image is set smaller rather than cut off.
  double title_scale = 0.6;
  const int title_room = o.width - left - 8;
  const int title_width = cv::getTextSize(o.title, cv::FONT_HERSHEY_SIMPLEX, title_scale, 1, nullptr).width;
  if (title_width > title_room) title_scale *= static_cast<double>(title_room) / title_width;
  cv::putText(img, o.title, {left, 24}, cv::FONT_HERSHEY_SIMPLEX, title_scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, o.x_label, {left + pw / 2 - 30, o.height - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!o.y_label.empty())
    cv::putText(img, o.y_label, {left + 4, top + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(80, 80, 80), 1,
                cv::LINE_AA);
  return img;
}

cv::Mat StackPlots(const std::vector<cv::Mat>& plots) {
  cv::Mat out;
  if (!plots.empty()) cv::vconcat(plots, out);
  return out;
}

}  // namespace geodesc
