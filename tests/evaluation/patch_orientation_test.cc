// The dominant gradient orientation: known on ramps, and it turns with the patch.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "evaluation/patch_orientation.h"
#include "support/error_of.h"
#include "support/test_images.h"

namespace geodesc {
namespace {

double AngleDiff(double a, double b) { return std::remainder(a - b, 2 * M_PI); }

// Intensity rising along direction th: the gradient points along th (steep
// enough that rounding to 8 bits barely bends it).
cv::Mat Ramp(double th) {
  cv::Mat p(65, 65, CV_8U);
  for (int y = 0; y < 65; ++y)
    for (int x = 0; x < 65; ++x)
      p.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(128 + 3.0 * ((x - 32) * std::cos(th) + (y - 32) * std::sin(th)));
  return p;
}

TEST(PatchOrientation, RampsGiveTheirDirection) {
  for (double deg : {0.0, 37.0, 90.0, 171.0, -100.0, -5.0}) {
    double th = deg * M_PI / 180;
    EXPECT_NEAR(AngleDiff(DominantGradientOrientation(Ramp(th), 6.4), th), 0, 2 * M_PI / 180) << deg;
  }
}

TEST(PatchOrientation, TurnsWithThePatch) {
  cv::Mat image = testing::TexturedImage(200, 200, 3), big;
  cv::GaussianBlur(image, big, cv::Size(), 2.0);
  cv::Mat patch = big(cv::Rect(67, 67, 65, 65)).clone();
  double base = DominantGradientOrientation(patch, 6.4);
  int close = 0;
  for (double deg : {25.0, 60.0, 135.0, -70.0}) {
    // Content turned by +deg on screen (y down) is cv::getRotationMatrix2D(-deg).
    cv::Mat R = cv::getRotationMatrix2D(cv::Point2f(99.5f, 99.5f), -deg, 1.0), turned;
    cv::warpAffine(big, turned, R, big.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    double a = DominantGradientOrientation(turned(cv::Rect(67, 67, 65, 65)).clone(), 6.4);
    close += std::abs(AngleDiff(a, base + deg * M_PI / 180)) < 6 * M_PI / 180;
  }
  EXPECT_GE(close, 3);  // a histogram peak may switch on resampling, rarely
}

TEST(PatchOrientation, FlatPatchAndBadInput) {
  EXPECT_EQ(DominantGradientOrientation(cv::Mat(65, 65, CV_8U, cv::Scalar(90)), 6.4), 0.0);
  EXPECT_NE(testing::ErrorOf([] { DominantGradientOrientation(cv::Mat(20, 30, CV_8U), 3); }).find("square"),
            std::string::npos);
}

}  // namespace
}  // namespace geodesc
