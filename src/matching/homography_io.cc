#include "matching/homography_io.h"

#include <cmath>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {

namespace {

cv::Mat FromFileStorage(const std::string& path, const std::string& text) {
  cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  Check(fs.isOpened(), path + ": not a readable homography file");
  cv::Mat H;
  for (cv::FileNodeIterator it = fs.root().begin(); it != fs.root().end(); ++it) {
    cv::FileNode node = *it;
    if (!node.isMap()) continue;
    node >> H;
    if (!H.empty()) break;
  }
  Check(!H.empty(), path + ": no matrix found in homography file");
  return H;
}

}  // namespace

cv::Mat ReadHomography(const std::string& path) { return ParseHomography(ReadFileText(path), path); }

cv::Mat ParseHomography(const std::string& text, const std::string& path) {
  Check(!text.empty(), path + ": empty homography file");
  cv::Mat H;
  if (text.find("opencv_storage") != std::string::npos || text.find("%YAML") == 0) {
    try {
      H = FromFileStorage(path, text);
    } catch (const cv::Exception& e) {
      throw Error(path + ": malformed homography file (" + e.err + ")");
    }
  } else {
    std::istringstream in(text);
    H = cv::Mat(3, 3, CV_64F);
    for (int i = 0; i < 9; ++i) {
      Check(static_cast<bool>(in >> H.at<double>(i / 3, i % 3)),
            path + ": expected 9 numbers (a 3x3 homography)");
    }
  }
  Check(H.rows == 3 && H.cols == 3, path + ": homography must be 3x3");
  H.convertTo(H, CV_64F);
  for (int i = 0; i < 9; ++i) Check(std::isfinite(H.at<double>(i / 3, i % 3)), path + ": non-finite homography");
  double h33 = H.at<double>(2, 2);
  Check(std::abs(h33) > 1e-12 && std::abs(cv::determinant(H)) > 1e-15, path + ": singular homography");
  return H / h33;
}

cv::Point2d ApplyHomography(const cv::Mat& H, double x, double y) {
  const double* h = H.ptr<double>();
  double w = h[6] * x + h[7] * y + h[8];
  return {(h[0] * x + h[1] * y + h[2]) / w, (h[3] * x + h[4] * y + h[5]) / w};
}

}  // namespace geodesc
