#include "matching/homography_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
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
    // Check the declared shape before OpenCV allocates it: a damaged file may
    // claim billions of columns (found by fuzzing).
    cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
    if (rows.empty() || cols.empty() || data.empty()) continue;  // not a matrix
    Check(rows.isInt() && cols.isInt() && static_cast<int>(rows) == 3 && static_cast<int>(cols) == 3 &&
              data.isSeq() && data.size() == 9,
          path + ": homography must be a 3x3 matrix");
    node >> H;
    if (!H.empty()) break;
  }
  Check(!H.empty(), path + ": no matrix found in homography file");
  return H;
}

// The value after the first "key:" as an integer, or -1.
long YamlInteger(const std::string& text, const char* key) {
  const size_t at = text.find(key);
  if (at == std::string::npos) return -1;
  const char* begin = text.c_str() + at + std::strlen(key);
  char* end = nullptr;
  const long v = std::strtol(begin, &end, 10);
  return end == begin ? -1 : v;
}

// OpenCV 4.6's YAML reader loops forever on some damaged files (found by
// fuzzing: fuzz/regressions/homography/yaml-hang.yml), so the one YAML layout
// a homography has is read here: rows: 3, cols: 3, data: [ 9 numbers ].
cv::Mat FromYaml(const std::string& path, const std::string& text) {
  Check(YamlInteger(text, "rows:") == 3 && YamlInteger(text, "cols:") == 3,
        path + ": homography must be a 3x3 matrix (rows: 3, cols: 3)");
  const size_t data = text.find("data:");
  const size_t open = data == std::string::npos ? data : text.find('[', data);
  const size_t close = open == std::string::npos ? open : text.find(']', open);
  Check(close != std::string::npos, path + ": no 'data: [ ... ]' in the YAML homography");
  std::string numbers = text.substr(open + 1, close - open - 1);
  std::replace(numbers.begin(), numbers.end(), ',', ' ');
  std::istringstream in(numbers);
  cv::Mat H(3, 3, CV_64F);
  for (int i = 0; i < 9; ++i)
    Check(static_cast<bool>(in >> H.at<double>(i / 3, i % 3)), path + ": expected 9 numbers in data: [ ... ]");
  std::string rest;
  Check(!(in >> rest), path + ": more than 9 numbers in data: [ ... ]");
  return H;
}

}  // namespace

cv::Mat ReadHomography(const std::string& path) { return ParseHomography(ReadFileText(path), path); }

cv::Mat ParseHomography(const std::string& text, const std::string& path) {
  Check(!text.empty(), path + ": empty homography file");
  // Homography files are text. OpenCV 4.6's XML reader dereferences a null
  // pointer on a file with a NUL byte inside a tag (found by fuzzing), so
  // binary bytes are rejected before it sees them.
  Check(std::none_of(text.begin(), text.end(),
                     [](char c) { return c == '\0' || (static_cast<unsigned char>(c) < 0x20 && !std::isspace(c)); }),
        path + ": not a text file (control or NUL bytes), not a homography");
  cv::Mat H;
  if (text.rfind("%YAML", 0) == 0) {
    H = FromYaml(path, text);
  } else if (text.find("opencv_storage") != std::string::npos) {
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
