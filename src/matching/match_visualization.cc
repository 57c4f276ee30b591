#include "matching/match_visualization.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/silence_stderr.h"

namespace geodesc {

namespace {

cv::Mat ToBgr(const cv::Mat& image) {
  Check(!image.empty() && image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3),
        "drawing matches needs 8-bit gray or BGR images");
  cv::Mat out;
  if (image.channels() == 1) cv::cvtColor(image, out, cv::COLOR_GRAY2BGR); else out = image.clone();
  return out;
}

// Well-separated hues for consecutive lines (golden-ratio steps round the
// colour wheel), bright enough to read on any photograph.
cv::Scalar DistinctColour(size_t i) {
  const double hue = std::fmod(0.1 + 0.6180339887 * static_cast<double>(i), 1.0) * 180.0;
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 230, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

// The two images side by side on a dark background, below a banner.
struct Panel {
  cv::Mat canvas;
  int offset_b = 0;  // x of the second image
  int top = 0;       // y of both images
};

Panel MakePanel(const cv::Mat& ia, const cv::Mat& ib, int banner) {
  Panel p;
  p.offset_b = ia.cols;
  p.top = banner;
  p.canvas = cv::Mat(std::max(ia.rows, ib.rows) + banner, ia.cols + ib.cols, CV_8UC3, cv::Scalar(32, 32, 32));
  ia.copyTo(p.canvas(cv::Rect(0, banner, ia.cols, ia.rows)));
  ib.copyTo(p.canvas(cv::Rect(ia.cols, banner, ib.cols, ib.rows)));
  return p;
}

void DrawLine(Panel& p, const Keypoint& ka, const Keypoint& kb, const cv::Scalar& colour, int thickness) {
  const cv::Point pa(cvRound(ka.x), cvRound(ka.y) + p.top);
  const cv::Point pb(cvRound(kb.x) + p.offset_b, cvRound(kb.y) + p.top);
  cv::line(p.canvas, pa, pb, colour, thickness, cv::LINE_AA);
  cv::circle(p.canvas, pa, 2 * thickness + 1, colour, thickness, cv::LINE_AA);
  cv::circle(p.canvas, pb, 2 * thickness + 1, colour, thickness, cv::LINE_AA);
}

void DrawText(Panel& p, const std::string& text, int banner) {
  const double scale = banner / 46.0;
  cv::putText(p.canvas, text, cv::Point(banner / 3, banner * 7 / 10), cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(255, 255, 255), std::max(1, banner / 28), cv::LINE_AA);
}

}  // namespace

void MatchDrawingOptions::Check() const { geodesc::Check(max_lines >= 0, "max_lines must be >= 0"); }

std::vector<size_t> SpreadMatchSubset(const Keypoints& a, const std::vector<Match>& matches,
                                      const std::vector<size_t>& candidates, size_t count, cv::Size size) {
  if (candidates.size() <= count) return candidates;
  // About `count` square cells over the image.
  const double w = std::max(1, size.width), h = std::max(1, size.height);
  const int cols = std::max(1, static_cast<int>(std::lround(std::sqrt(count * w / h))));
  const int rows = std::max(1, static_cast<int>((count + cols - 1) / cols));
  std::vector<std::vector<size_t>> cells(static_cast<size_t>(cols) * rows);
  for (size_t i : candidates) {
    const Keypoint& k = a[matches[i].a];
    const int cx = std::clamp(static_cast<int>(k.x / w * cols), 0, cols - 1);
    const int cy = std::clamp(static_cast<int>(k.y / h * rows), 0, rows - 1);
    cells[static_cast<size_t>(cy) * cols + cx].push_back(i);
  }
  std::vector<size_t> out;
  for (size_t round = 0; out.size() < count; ++round)
    for (const auto& cell : cells)
      if (round < cell.size() && out.size() < count) out.push_back(cell[round]);
  return out;
}

cv::Mat DrawMatches(const cv::Mat& image_a, const Keypoints& a, const cv::Mat& image_b, const Keypoints& b,
                    const std::vector<Match>& matches, const std::vector<bool>& inlier,
                    const MatchDrawingOptions& options) {
  options.Check();
  const cv::Mat ia = ToBgr(image_a), ib = ToBgr(image_b);
  std::vector<size_t> inliers, outliers;
  for (size_t i = 0; i < matches.size(); ++i) {
    Check(matches[i].a < a.size() && matches[i].b < b.size(), "a match's keypoint index is out of range");
    (i < inlier.size() && inlier[i] ? inliers : outliers).push_back(i);
  }
  const int banner = std::max(28, (ia.cols + ib.cols) / 45);
  const int thickness = std::max(1, (ia.cols + ib.cols) / 1200);
  const std::string head = options.caption.empty() ? "" : options.caption + "; ";

  if (!options.all_matches) {
    const size_t count = options.max_lines == 0 ? inliers.size() : static_cast<size_t>(options.max_lines);
    const std::vector<size_t> drawn = SpreadMatchSubset(a, matches, inliers, count, ia.size());
    Panel p = MakePanel(ia, ib, banner);
    for (size_t j = 0; j < drawn.size(); ++j)
      DrawLine(p, a[matches[drawn[j]].a], b[matches[drawn[j]].b], DistinctColour(j), thickness);
    DrawText(p, head + std::to_string(drawn.size()) + " of " + std::to_string(inliers.size()) + " inliers drawn",
             banner);
    return p.canvas;
  }
  Panel top = MakePanel(ia, ib, banner), bottom = MakePanel(ia, ib, banner);
  for (size_t i : inliers) DrawLine(top, a[matches[i].a], b[matches[i].b], cv::Scalar(60, 220, 60), thickness);
  // Magenta, not red: red lines vanish on red surfaces (graf's graffiti).
  for (size_t i : outliers) DrawLine(bottom, a[matches[i].a], b[matches[i].b], cv::Scalar(230, 40, 230), thickness);
  DrawText(top, head + "all " + std::to_string(inliers.size()) + " inliers (green)", banner);
  DrawText(bottom, "all " + std::to_string(outliers.size()) + " outliers (magenta)", banner);
  cv::Mat canvas;
  cv::vconcat(top.canvas, bottom.canvas, canvas);
  return canvas;
}

void WriteImageAtomic(const std::string& path, const cv::Mat& image) {
  std::string temp = TempPathFor(path);
  bool ok = false;
  try {
    SilenceStderr quiet;  // libpng prints its own "Write Error" on a full disk
    ok = cv::imwrite(temp, image);
  } catch (const cv::Exception& e) {
    std::remove(temp.c_str());
    throw Error(path + ": cannot write image (" + e.err + ")");
  }
  if (!ok) {
    std::remove(temp.c_str());
    throw Error(path + ": cannot write image (disk full, unwritable directory or unknown extension)");
  }
  CommitTempFile(temp, path);
}

}  // namespace geodesc
