// Loading photographs as 8-bit grayscale, with clear errors for anything that
// is not a usable image.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace geodesc {

// Reads `path` as an 8-bit single-channel image. 16-bit images are scaled to
// 8 bits, colour and alpha channels are converted to luminance. Throws Error
// naming the file for a missing, empty, truncated or non-image file, and for
// images smaller than `min_side` pixels on either side.
cv::Mat LoadGrayImage(const std::string& path, int min_side = 16);
// Reads `path` as 8-bit BGR for pictures (gray files give three equal
// channels); the same errors as LoadGrayImage.
cv::Mat LoadColorImage(const std::string& path);
// The same from a file's bytes already in memory; `name` is used in errors.
cv::Mat DecodeGrayImage(const std::vector<uint8_t>& bytes, const std::string& name, int min_side = 16);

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
