#include "image/scale_space.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "support/test_images.h"

namespace geodesc {
namespace {

// Dropping the fine levels must not change the coarse ones: the kept levels are
// the same pixels, and NearestLevel names the same level through the offset.
TEST(ScaleSpace, MinSigmaDropsFineLevelsAndKeepsTheRestIdentical) {
  cv::Mat img = testing::TexturedImage(320, 240, 3);
  ScaleSpace all(img, 20.0);
  ScaleSpace coarse(img, 5.0, 20.0);
  const int offset = all.NearestLevel(5.0);
  ASSERT_GT(offset, 0);
  ASSERT_EQ(coarse.num_levels(), all.num_levels() - offset);
  EXPECT_NEAR(coarse.level(0).sigma, all.level(offset).sigma, 1e-12);
  for (int i = 0; i < coarse.num_levels(); ++i) {
    const ScaleLevel& a = all.level(offset + i);
    const ScaleLevel& b = coarse.level(i);
    EXPECT_EQ(a.step, b.step);
    ASSERT_EQ(a.image.size(), b.image.size());
    EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0) << "level " << i;
  }
  for (double sigma : {5.0, 7.3, 12.0, 19.9})
    EXPECT_EQ(coarse.level(coarse.NearestLevel(sigma)).sigma, all.level(all.NearestLevel(sigma)).sigma);
  EXPECT_EQ(coarse.NearestLevel(1.0), 0);  // below the kept range: the finest kept level
}

TEST(ScaleSpace, MinSigmaBeyondTheCoarsestLevelKeepsOne) {
  cv::Mat img = testing::TexturedImage(40, 30, 1);
  ScaleSpace s(img, 500.0, 1000.0);
  ASSERT_EQ(s.num_levels(), 1);
  EXPECT_EQ(s.NearestLevel(600.0), 0);
  EXPECT_THROW(ScaleSpace(img, 3.0, 2.0), std::exception);
}

}  // namespace
}  // namespace geodesc
