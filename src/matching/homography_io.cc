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

// The integer after the first `key`, or -1.
long YamlInteger(const std::string& text, const char* key) {
  const size_t at = text.find(key);
  if (at == std::string::npos) return -1;
  const char* begin = text.c_str() + at + std::strlen(key);
  char* end = nullptr;
  const long v = std::strtol(begin, &end, 10);
  return end == begin ? -1 : v;
}

// OpenCV 4.6's FileStorage readers fail on damaged files: the YAML one loops
// forever, the XML one dereferences NULL (found by fuzzing:
// fuzz/regressions/homography/). So the one layout a homography file has is
// read here, in both syntaxes: rows 3, cols 3 and 9 numbers, the first matrix
// of the file.
cv::Mat FromStorage(const std::string& path, const std::string& text, bool xml) {
  Check(YamlInteger(text, xml ? "<rows>" : "rows:") == 3 && YamlInteger(text, xml ? "<cols>" : "cols:") == 3,
        path + ": homography must be a 3x3 matrix (rows 3, cols 3)");
  const size_t data = text.find(xml ? "<data>" : "data:");
  const size_t open = data == std::string::npos ? data : xml ? data + 5 : text.find('[', data);
  const size_t close = open == std::string::npos ? open : text.find(xml ? "</data>" : "]", open);
  Check(close != std::string::npos, path + (xml ? ": no <data>...</data>" : ": no 'data: [ ... ]'") +
                                        " in the homography file");
  std::string numbers = text.substr(open + 1, close - open - 1);
  std::replace(numbers.begin(), numbers.end(), ',', ' ');
  std::istringstream in(numbers);
  cv::Mat H(3, 3, CV_64F);
  for (int i = 0; i < 9; ++i)
    Check(static_cast<bool>(in >> H.at<double>(i / 3, i % 3)), path + ": expected 9 numbers in the matrix data");
  std::string rest;
  Check(!(in >> rest), path + ": more than 9 numbers in the matrix data");
  return H;
}

}  // namespace

cv::Mat ReadHomography(const std::string& path) { return ParseHomography(ReadFileText(path), path); }

cv::Mat ParseHomography(const std::string& text, const std::string& path) {
  Check(!text.empty(), path + ": empty homography file");
  // Homography files are text (OpenCV's XML reader, used here before, crashed
  // on a NUL byte inside a tag: found by fuzzing).
  Check(std::none_of(text.begin(), text.end(),
                     [](char c) { return c == '\0' || (static_cast<unsigned char>(c) < 0x20 && !std::isspace(c)); }),
        path + ": not a text file (control or NUL bytes), not a homography");
  cv::Mat H;
  if (text.rfind("%YAML", 0) == 0) {
    H = FromStorage(path, text, false);
  } else if (text.find("opencv_storage") != std::string::npos) {
    H = FromStorage(path, text, true);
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
