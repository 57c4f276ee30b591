// Loading photographs as 8-bit grayscale, with clear errors for anything that
// is not a usable image.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace geodesc {

// The largest image read by default (--max-image-pixels): 100 MP, a 12k x 8k
// photo. Above it an image is refused before it is decoded, so that a header
// claiming 20000 x 20000 pixels cannot make extraction run without bound.
constexpr int64_t kDefaultMaxImagePixels = 100'000'000;

// Reads `path` as an 8-bit single-channel image. 16-bit images are scaled to
// 8 bits, colour and alpha channels are converted to luminance. Throws Error
// naming the file for a missing, empty, truncated or non-image file, for
// images smaller than `min_side` pixels on either side and for images of more
// than `max_pixels` pixels (read from the header before decoding where the
// format's header is read: JPEG, PNG, BMP, PNM, WebP).
cv::Mat LoadGrayImage(const std::string& path, int min_side = 16, int64_t max_pixels = kDefaultMaxImagePixels);
// Reads `path` as 8-bit BGR for pictures (gray files give three equal
// channels); the same errors as LoadGrayImage.
cv::Mat LoadColorImage(const std::string& path, int64_t max_pixels = kDefaultMaxImagePixels);
// The same from a file's bytes already in memory; `name` is used in errors.
cv::Mat DecodeGrayImage(const std::vector<uint8_t>& bytes, const std::string& name, int min_side = 16,
                        int64_t max_pixels = kDefaultMaxImagePixels);

// What a file's header says, read without decoding it.
struct ImageHeader {
  bool known = false;     // a format whose size is read here: JPEG, PNG, BMP, PNM, WebP
  int64_t width = 0, height = 0;
  // JPEG only: the data end before the end-of-image marker. libjpeg decodes the
  // missing rows as flat grey with only a warning, so a cut-off download would
  // otherwise give features of half an image.
  bool truncated = false;
};
ImageHeader ReadImageHeader(const uint8_t* data, size_t size);

// Throws Error naming `name` and --max-image-pixels if width x height > max_pixels.
void CheckImagePixels(int64_t width, int64_t height, const std::string& name, int64_t max_pixels);

// Converts an image of any depth/channel count OpenCV can decode to 8-bit gray.
cv::Mat ToGray8(const cv::Mat& image);

// Throws Error naming `name` if `image` is smaller than `min_side` pixels on
// either side (the loaders' check, also for images handed over in memory).
void CheckImageSize(const cv::Mat& image, const std::string& name, int min_side = 16);

// The image files (by extension: jpg, jpeg, png, bmp, tif, tiff, pgm, ppm, webp)
// directly inside `dir`, sorted by name. Throws Error if `dir` is not a
// directory or holds no images.
std::vector<std::string> ListImages(const std::string& dir);

bool HasImageExtension(const std::string& path);

}  // namespace geodesc
