#include "matching/match_visualization.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/silence_stderr.h"

namespace geodesc {

cv::Mat DrawMatches(const cv::Mat& image_a, const Keypoints& a, const cv::Mat& image_b, const Keypoints& b,
                    const std::vector<Match>& matches, const std::vector<bool>& inlier, bool draw_outliers,
                    const std::string& caption) {
  auto to_bgr = [](const cv::Mat& img) {
    cv::Mat out;
    if (img.channels() == 1) cv::cvtColor(img, out, cv::COLOR_GRAY2BGR); else out = img.clone();
    return out;
  };
  cv::Mat ia = to_bgr(image_a), ib = to_bgr(image_b);
  const int height = std::max(ia.rows, ib.rows), banner = 28;
  cv::Mat canvas(height + banner, ia.cols + ib.cols, CV_8UC3, cv::Scalar(32, 32, 32));
  ia.copyTo(canvas(cv::Rect(0, banner, ia.cols, ia.rows)));
  ib.copyTo(canvas(cv::Rect(ia.cols, banner, ib.cols, ib.rows)));
  const int thickness = std::max(1, std::max(canvas.cols, canvas.rows) / 1500);
  for (int pass = 0; pass < 2; ++pass) {  // outliers first, inliers on top
    for (size_t i = 0; i < matches.size(); ++i) {
      bool in = i < inlier.size() && inlier[i];
      if ((pass == 0) == in) continue;
      if (!in && !draw_outliers) continue;
      const Keypoint& ka = a[matches[i].a];
      const Keypoint& kb = b[matches[i].b];
      cv::Point pa(cvRound(ka.x), cvRound(ka.y) + banner), pb(cvRound(kb.x) + ia.cols, cvRound(kb.y) + banner);
      cv::Scalar colour = in ? cv::Scalar(60, 220, 60) : cv::Scalar(40, 40, 230);
      cv::line(canvas, pa, pb, colour, thickness, cv::LINE_AA);
      cv::circle(canvas, pa, 2 * thickness, colour, thickness, cv::LINE_AA);
      cv::circle(canvas, pb, 2 * thickness, colour, thickness, cv::LINE_AA);
    }
  }
  cv::putText(canvas, caption, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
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
