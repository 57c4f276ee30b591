#include "image/image_io.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/error_of.h"
#include "support/test_images.h"

namespace geodesc {
namespace {

std::vector<uint8_t> Encode(const std::string& ext, const cv::Mat& image) {
  std::vector<uint8_t> bytes;
  cv::imencode(ext, image, bytes);
  return bytes;
}

// The size is read from the header, before anything is decoded.
TEST(ImageHeader, ReadsTheSizeOfEachFormat) {
  const cv::Mat gray = testing::TexturedImage(37, 23, 1);
  cv::Mat color;
  cv::cvtColor(gray, color, cv::COLOR_GRAY2BGR);
  for (const char* ext : {".jpg", ".png", ".bmp", ".pgm", ".ppm", ".webp"}) {
    const std::vector<uint8_t> bytes = Encode(ext, std::string(ext) == ".pgm" ? gray : color);
    if (bytes.empty()) continue;  // a codec this OpenCV lacks
    const ImageHeader h = ReadImageHeader(bytes.data(), bytes.size());
    EXPECT_TRUE(h.known) << ext;
    EXPECT_EQ(h.width, 37) << ext;
    EXPECT_EQ(h.height, 23) << ext;
    EXPECT_FALSE(h.truncated) << ext;
  }
  std::vector<uint8_t> vp8l;  // lossless (VP8L) above quality 100
  cv::imencode(".webp", color, vp8l, {cv::IMWRITE_WEBP_QUALITY, 101});
  if (!vp8l.empty()) {
    const ImageHeader h = ReadImageHeader(vp8l.data(), vp8l.size());
    EXPECT_EQ(h.width, 37);
    EXPECT_EQ(h.height, 23);
  }
  const std::string text = "not an image";
  EXPECT_FALSE(ReadImageHeader(reinterpret_cast<const uint8_t*>(text.data()), text.size()).known);
}

// libjpeg decodes a cut-off JPEG's missing rows as flat grey with only a
// warning: features of part of an image. Refused, at any cut.
TEST(ImageHeader, TruncatedJpegIsRefused) {
  const std::vector<uint8_t> jpeg = Encode(".jpg", testing::TexturedImage(320, 240, 2));
  EXPECT_EQ(DecodeGrayImage(jpeg, "whole.jpg").cols, 320);
  for (size_t keep : {jpeg.size() - 2, jpeg.size() * 2 / 3, jpeg.size() / 3, size_t{400}}) {
    const std::vector<uint8_t> cut(jpeg.begin(), jpeg.begin() + keep);
    EXPECT_TRUE(ReadImageHeader(cut.data(), cut.size()).truncated) << keep;
    const std::string e = testing::ErrorOf([&] { DecodeGrayImage(cut, "cut.jpg"); });
    EXPECT_NE(e.find("cut.jpg: not a readable image (truncated JPEG"), std::string::npos) << keep << ": " << e;
  }
  std::vector<uint8_t> trailing = jpeg;  // bytes after the end marker are harmless
  trailing.insert(trailing.end(), {0, 1, 2, 3});
  EXPECT_EQ(DecodeGrayImage(trailing, "trailing.jpg").rows, 240);
}

// A 20000 x 20000 claim in a small file is refused before decoding; the limit
// is the caller's (--max-image-pixels), and applies after decoding to formats
// whose header is not read here.
TEST(ImageHeader, ImagesAboveThePixelLimitAreRefused) {
  const cv::Mat gray = testing::TexturedImage(64, 48, 3);
  const std::vector<uint8_t> claim = testing::JpegClaimingSize(gray, 20000, 20000);
  ASSERT_FALSE(claim.empty());
  const ImageHeader h = ReadImageHeader(claim.data(), claim.size());
  EXPECT_EQ(h.width, 20000);
  EXPECT_EQ(h.height, 20000);
  const std::string e = testing::ErrorOf([&] { DecodeGrayImage(claim, "huge.jpg"); });
  EXPECT_NE(e.find("huge.jpg: image is 20000x20000 pixels (400.0 MP), above --max-image-pixels 100000000"),
            std::string::npos) << e;
  const std::vector<uint8_t> png = Encode(".png", gray);
  EXPECT_EQ(DecodeGrayImage(png, "a.png", 16, 64 * 48).cols, 64);
  EXPECT_NE(testing::ErrorOf([&] { DecodeGrayImage(png, "a.png", 16, 64 * 48 - 1); }).find("--max-image-pixels"),
            std::string::npos);
  const std::vector<uint8_t> tiff = Encode(".tif", gray);
  if (!tiff.empty()) {
    EXPECT_FALSE(ReadImageHeader(tiff.data(), tiff.size()).known);
    EXPECT_NE(testing::ErrorOf([&] { DecodeGrayImage(tiff, "a.tif", 16, 1000); }).find("--max-image-pixels"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace geodesc
