// Patch sharpness: exact on a checkerboard, zero when flat, lower when blurred.
#include "features/patch_sharpness.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "support/error_of.h"
#include "support/test_images.h"

namespace geodesc {
namespace {

TEST(PatchSharpness, CheckerboardFlatAndBlurred) {
  cv::Mat checker(32, 32, CV_8U);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) checker.at<uint8_t>(y, x) = (x + y) % 2 ? 200 : 50;
  // Standardised to +-1, every interior Laplacian is -+8: 64.
  EXPECT_NEAR(PatchSharpness(checker.ptr<uint8_t>(), 32), 64.0, 1e-3);
  cv::Mat flat(32, 32, CV_8U, cv::Scalar(77));
  EXPECT_EQ(PatchSharpness(flat.ptr<uint8_t>(), 32), 0.0);
  cv::Mat texture = testing::TexturedImage(32, 32, 4), blurred;
  cv::GaussianBlur(texture, blurred, cv::Size(), 1.5);
  EXPECT_GT(PatchSharpness(texture.ptr<uint8_t>(), 32), 2 * PatchSharpness(blurred.ptr<uint8_t>(), 32));
  EXPECT_NE(testing::ErrorOf([&] { PatchSharpness(flat.ptr<uint8_t>(), 2); }).find("at least 3"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
