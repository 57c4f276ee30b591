#include "image/image_io.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/silence_stderr.h"

namespace geodesc {
namespace fs = std::filesystem;

cv::Mat ToGray8(const cv::Mat& image) {
  cv::Mat gray;
  switch (image.channels()) {
    case 1: gray = image; break;
    case 3: cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY); break;
    default: throw Error("unsupported channel count " + std::to_string(image.channels()));
  }
  if (gray.depth() == CV_8U) return gray;
  cv::Mat out;
  switch (gray.depth()) {
    case CV_16U: gray.convertTo(out, CV_8U, 255.0 / 65535.0); break;
    case CV_16S: gray.convertTo(out, CV_8U, 255.0 / 32767.0); break;
    case CV_32F:
    case CV_64F: gray.convertTo(out, CV_8U, 255.0); break;  // float images are in [0, 1]
    default: gray.convertTo(out, CV_8U); break;
  }
  return out;
}

cv::Mat LoadGrayImage(const std::string& path, int min_side) {
  return DecodeGrayImage(ReadFileBytes(path), path, min_side);  // clear error for missing files
}

cv::Mat DecodeGrayImage(const std::vector<uint8_t>& bytes, const std::string& path, int min_side) {
  Check(!bytes.empty(), path + ": empty file");
  cv::Mat raw;
  try {
    SilenceStderr quiet;  // libpng/libjpeg would print their own complaint
    raw = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot decode image (" + e.err + ")");
  }
  Check(!raw.empty(), path + ": not a readable image (corrupt, truncated or unknown format)");
  cv::Mat gray = ToGray8(raw);
  CheckImageSize(gray, path, min_side);
  return gray;
}

void CheckImageSize(const cv::Mat& image, const std::string& name, int min_side) {
  Check(image.cols >= min_side && image.rows >= min_side,
        name + ": image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
            " pixels, need at least " + std::to_string(min_side) + " on each side");
}

cv::Mat LoadColorImage(const std::string& path) {
  const std::vector<uint8_t> bytes = ReadFileBytes(path);
  Check(!bytes.empty(), path + ": empty file");
  cv::Mat bgr;
  try {
    SilenceStderr quiet;
    bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot decode image (" + e.err + ")");
  }
  Check(!bgr.empty(), path + ": not a readable image (corrupt, truncated or unknown format)");
  return bgr;
}

bool HasImageExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  static const char* kExts[] = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".webp"};
  return std::any_of(std::begin(kExts), std::end(kExts), [&](const char* e) { return ext == e; });
}

std::vector<std::string> ListImages(const std::string& dir) {
  std::error_code ec;
  Check(fs::is_directory(dir, ec), dir + ": not a directory");
  std::vector<std::string> images;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file() && HasImageExtension(entry.path().string()))
      images.push_back(entry.path().string());
  }
  std::sort(images.begin(), images.end());
  Check(!images.empty(), dir + ": no images found (looked for jpg, png, bmp, tif, pgm, ppm, webp)");
  return images;
}

}  // namespace geodesc
