#include "image/image_io.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

namespace {

uint32_t Big16(const uint8_t* p) { return uint32_t{p[0]} << 8 | p[1]; }
uint32_t Big32(const uint8_t* p) { return Big16(p) << 16 | Big16(p + 2); }
uint32_t Little16(const uint8_t* p) { return uint32_t{p[1]} << 8 | p[0]; }
uint32_t Little32(const uint8_t* p) { return Little16(p + 2) << 16 | Little16(p); }

// JPEG: walks the marker segments to the frame header (SOFn) for the size and
// on through every scan's entropy-coded data (where 0xFF is always followed by
// 0x00 or a restart marker) to the end-of-image marker.
ImageHeader ReadJpegHeader(const uint8_t* p, size_t n) {
  ImageHeader h;
  h.known = true;
  h.truncated = true;
  size_t i = 2;  // after SOI
  while (i + 2 <= n) {
    if (p[i] != 0xFF) {  // stray bytes between segments: skipped, as libjpeg does
      ++i;
      continue;
    }
    const uint8_t marker = p[i + 1];
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    i += 2;
    if (marker == 0xD9) {  // EOI
      h.truncated = false;
      return h;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length field
    if (i + 2 > n) return h;
    const size_t length = Big16(p + i);
    if (length < 2 || i + length > n) return h;
    const bool frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (frame && length >= 7) {
      h.height = Big16(p + i + 3);
      h.width = Big16(p + i + 5);
    }
    i += length;
    if (marker == 0xDA) {  // SOS: entropy-coded data up to the next marker
      while (i + 1 < n && !(p[i] == 0xFF && p[i + 1] != 0x00 && !(p[i + 1] >= 0xD0 && p[i + 1] <= 0xD7))) ++i;
    }
  }
  return h;
}

// PNM (P1-P6): width and height are the header's first two decimal numbers.
ImageHeader ReadPnmHeader(const uint8_t* p, size_t n) {
  ImageHeader h;
  size_t i = 2;
  int64_t values[2];
  for (int64_t& v : values) {
    while (i < n && (std::isspace(p[i]) || p[i] == '#')) {
      if (p[i] == '#') while (i < n && p[i] != '\n') ++i;
      else ++i;
    }
    if (i >= n || !std::isdigit(p[i])) return h;
    v = 0;
    while (i < n && std::isdigit(p[i]) && v < (int64_t{1} << 40)) v = v * 10 + (p[i++] - '0');
  }
  h.known = true;
  h.width = values[0];
  h.height = values[1];
  return h;
}

// WebP: the RIFF container's first chunk, lossy (VP8), lossless (VP8L) or extended (VP8X).
ImageHeader ReadWebpHeader(const uint8_t* p, size_t n) {
  ImageHeader h;
  if (n >= 30 && std::memcmp(p + 12, "VP8 ", 4) == 0) {
    h.width = Little16(p + 26) & 0x3FFF;
    h.height = Little16(p + 28) & 0x3FFF;
  } else if (n >= 25 && std::memcmp(p + 12, "VP8L", 4) == 0) {
    const uint32_t bits = Little32(p + 21);
    h.width = (bits & 0x3FFF) + 1;
    h.height = ((bits >> 14) & 0x3FFF) + 1;
  } else if (n >= 30 && std::memcmp(p + 12, "VP8X", 4) == 0) {
    h.width = (Little32(p + 24) & 0xFFFFFF) + 1;
    h.height = (Little32(p + 27) & 0xFFFFFF) + 1;
  } else {
    return h;
  }
  h.known = true;
  return h;
}

cv::Mat Decode(const std::vector<uint8_t>& bytes, const std::string& path, int flags, int64_t max_pixels) {
  Check(!bytes.empty(), path + ": empty file");
  const ImageHeader header = ReadImageHeader(bytes.data(), bytes.size());
  if (header.known) CheckImagePixels(header.width, header.height, path, max_pixels);
  Check(!header.truncated, path + ": not a readable image (truncated JPEG: the data end before its end marker)");
  cv::Mat image;
  try {
    SilenceStderr quiet;  // libpng/libjpeg would print their own complaint
    image = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot decode image (" + e.err + ")");
  }
  Check(!image.empty(), path + ": not a readable image (corrupt, truncated or unknown format)");
  CheckImagePixels(image.cols, image.rows, path, max_pixels);  // the formats whose header is not read here
  return image;
}

}  // namespace

ImageHeader ReadImageHeader(const uint8_t* p, size_t n) {
  ImageHeader h;
  if (n >= 4 && p[0] == 0xFF && p[1] == 0xD8 && p[2] == 0xFF) return ReadJpegHeader(p, n);
  if (n >= 24 && std::memcmp(p, "\x89PNG\r\n\x1a\n", 8) == 0 && std::memcmp(p + 12, "IHDR", 4) == 0) {
    h.known = true;
    h.width = Big32(p + 16);
    h.height = Big32(p + 20);
  } else if (n >= 26 && p[0] == 'B' && p[1] == 'M') {
    h.known = true;
    if (Little32(p + 14) == 12) {  // OS/2 core header: 16-bit sizes
      h.width = Little16(p + 18);
      h.height = Little16(p + 20);
    } else {
      h.width = std::abs(static_cast<int64_t>(static_cast<int32_t>(Little32(p + 18))));
      h.height = std::abs(static_cast<int64_t>(static_cast<int32_t>(Little32(p + 22))));  // < 0: top-down rows
    }
  } else if (n >= 3 && p[0] == 'P' && p[1] >= '1' && p[1] <= '6') {
    return ReadPnmHeader(p, n);
  } else if (n >= 16 && std::memcmp(p, "RIFF", 4) == 0 && std::memcmp(p + 8, "WEBP", 4) == 0) {
    return ReadWebpHeader(p, n);
  }
  return h;
}

void CheckImagePixels(int64_t width, int64_t height, const std::string& name, int64_t max_pixels) {
  if (width * height <= max_pixels) return;
  char mp[32];
  std::snprintf(mp, sizeof mp, "%.1f", width * height / 1e6);
  throw Error(name + ": image is " + std::to_string(width) + "x" + std::to_string(height) + " pixels (" + mp +
              " MP), above --max-image-pixels " + std::to_string(max_pixels));
}

cv::Mat LoadGrayImage(const std::string& path, int min_side, int64_t max_pixels) {
  return DecodeGrayImage(ReadFileBytes(path), path, min_side, max_pixels);  // clear error for missing files
}

cv::Mat DecodeGrayImage(const std::vector<uint8_t>& bytes, const std::string& path, int min_side, int64_t max_pixels) {
  cv::Mat gray = ToGray8(Decode(bytes, path, cv::IMREAD_UNCHANGED, max_pixels));
  CheckImageSize(gray, path, min_side);
  return gray;
}

void CheckImageSize(const cv::Mat& image, const std::string& name, int min_side) {
  Check(image.cols >= min_side && image.rows >= min_side,
        name + ": image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
            " pixels, need at least " + std::to_string(min_side) + " on each side");
}

cv::Mat LoadColorImage(const std::string& path, int64_t max_pixels) {
  return Decode(ReadFileBytes(path), path, cv::IMREAD_COLOR, max_pixels);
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
