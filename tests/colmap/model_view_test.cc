#include "colmap/model_view.h"

#include <gtest/gtest.h>

namespace geodesc::colmap {
namespace {

// A red wall of points in the plane z = 5 seen by two cameras at z = 0.
SparseModel Wall() {
  SparseModel m;
  int64_t id = 1;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 20; ++j) {
      Point3D p;
      p.point3D_id = id;
      p.xyz = Eigen::Vector3d(-2 + 0.1 * i, -1 + 0.1 * j, 5);
      p.rgb = {255, 0, 0};
      m.points3D[id++] = p;
    }
  for (uint32_t k = 1; k <= 2; ++k) {
    Image image;
    image.image_id = k;
    image.tvec = Eigen::Vector3d(k == 1 ? 1.0 : -1.0, 0, 0);  // centre = -t (identity rotation)
    m.images[k] = image;
  }
  return m;
}

int CountColour(const cv::Mat& img, cv::Vec3b bgr) {
  int n = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) n += img.at<cv::Vec3b>(r, c) == bgr;
  return n;
}

TEST(ModelView, DrawsTheWallFromTheFrontAndTheCameras) {
  cv::Mat img = DrawModelView(Wall(), 400, "wall");
  ASSERT_EQ(img.size(), cv::Size(400, 400));
  // The wall's two largest directions are x and y: seen from the front, its 800
  // points land on distinct pixels (a side view would stack them on a line).
  EXPECT_GT(CountColour(img, cv::Vec3b(0, 0, 255)), 700);
  EXPECT_GT(CountColour(img, cv::Vec3b(0, 0, 220)), 2 * 50);  // two filled camera discs
  // The wall spans 4 x 2: wider than high on the canvas.
  int top = img.rows, bottom = 0, left = img.cols, right = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c)
      if (img.at<cv::Vec3b>(r, c) == cv::Vec3b(0, 0, 255)) {
        top = std::min(top, r); bottom = std::max(bottom, r);
        left = std::min(left, c); right = std::max(right, c);
      }
  EXPECT_NEAR(static_cast<double>(right - left) / (bottom - top), 2.0, 0.2);
}

TEST(ModelView, EmptyModelIsABlankCanvasWithItsCaption) {
  cv::Mat img = DrawModelView(SparseModel{}, 300, "empty");
  EXPECT_EQ(img.size(), cv::Size(300, 300));
  EXPECT_EQ(CountColour(img, cv::Vec3b(0, 0, 220)), 0);
}

}  // namespace
}  // namespace geodesc::colmap
