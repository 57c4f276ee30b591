// The rendered test scene itself: deterministic, fully covered, and
// consistent with its cameras (the end-to-end tests rely on all three).
#include "support/synthetic_scene.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

namespace geodesc::testing {
namespace {

TEST(SyntheticScene, DeterministicAndTextured) {
  SyntheticSceneOptions options;
  options.num_views = 2;
  const SyntheticScene a = RenderRoomCorner(options);
  const SyntheticScene b = RenderRoomCorner(options);
  ASSERT_EQ(a.views.size(), 2u);
  for (size_t i = 0; i < a.views.size(); ++i) {
    const cv::Mat& image = a.views[i].image;
    EXPECT_EQ(image.type(), CV_8UC1);
    EXPECT_EQ(image.cols, 640);
    EXPECT_EQ(image.rows, 480);
    EXPECT_EQ(cv::norm(image, b.views[i].image, cv::NORM_INF), 0);
    cv::Scalar mean, stddev;
    cv::meanStdDev(image, mean, stddev);
    EXPECT_GT(stddev[0], 30);                                      // strongly textured
    EXPECT_LT(cv::countNonZero(image == 0), image.total() / 100);  // the planes fill the view
  }
  options.seed = 8;
  EXPECT_GT(cv::norm(RenderRoomCorner(options).views[0].image, a.views[0].image, cv::NORM_L1), 0);
}

TEST(SyntheticScene, RayCastAgreesWithCameras) {
  SyntheticSceneOptions options;
  options.num_views = 3;
  const SyntheticScene scene = RenderRoomCorner(options);
  for (int v = 0; v < 3; ++v) {
    const SyntheticView& view = scene.views[v];
    EXPECT_TRUE(view.R.isUnitary(1e-12));
    EXPECT_NEAR(view.R.determinant(), 1, 1e-12);
    for (const Eigen::Vector2d& pixel :
         {Eigen::Vector2d(100, 50), Eigen::Vector2d(320, 240), Eigen::Vector2d(600, 470)}) {
      const std::optional<Eigen::Vector3d> X = RayCast(scene, v, pixel);
      ASSERT_TRUE(X.has_value());
      // On one of the planes x = 0, y = 0, z = 0.
      EXPECT_NEAR(X->cwiseAbs().minCoeff(), 0, 1e-9);
      const Eigen::Vector3d x = view.K * (view.R * *X + view.t);
      EXPECT_NEAR(x.x() / x.z(), pixel.x(), 1e-6);
      EXPECT_NEAR(x.y() / x.z(), pixel.y(), 1e-6);
    }
  }
  // The middle camera looks into the corner, with the floor below it.
  const Eigen::Vector3d centre = scene.views[1].Center();
  EXPECT_NEAR(centre.y(), options.camera_height, 1e-9);
  EXPECT_NEAR(RayCast(scene, 1, {320, 479})->y(), 0, 1e-9);
}

}  // namespace
}  // namespace geodesc::testing
