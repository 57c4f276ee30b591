// PixelToNormalized undoes ProjectToPixel for every model it supports, with
// real distortion; ProjectionJacobian is its derivative; CalibrationMatrix
// reads the right parameters.
#include "colmap/camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/error_of.h"

namespace geodesc::colmap {
namespace {

Camera MakeCamera(int model_id, std::vector<double> params) {
  Camera c;
  c.model_id = model_id;
  c.width = 800;
  c.height = 600;
  c.params = std::move(params);
  return c;
}

TEST(Camera, PixelToNormalizedInvertsTheProjection) {
  const std::vector<Camera> cameras = {
      MakeCamera(kSimplePinhole, {700, 400, 300}), MakeCamera(kPinhole, {700, 650, 401, 299}),
      MakeCamera(kSimpleRadial, {700, 400, 300, -0.08}), MakeCamera(kRadial, {700, 400, 300, 0.05, -0.02}),
      MakeCamera(kOpenCV, {700, 690, 400, 300, -0.1, 0.03, 0.001, -0.002})};
  for (const Camera& camera : cameras) {
    for (double x = -0.5; x <= 0.5; x += 0.25) {
      for (double y = -0.4; y <= 0.4; y += 0.2) {
        const Eigen::Vector2d pixel = ProjectToPixel(camera, Eigen::Vector3d(x, y, 1));
        const Eigen::Vector2d n = PixelToNormalized(camera, pixel);
        ASSERT_TRUE(n.allFinite()) << CameraModelName(camera.model_id) << " " << x << " " << y;
        EXPECT_NEAR(n.x(), x, 1e-8) << CameraModelName(camera.model_id);
        EXPECT_NEAR(n.y(), y, 1e-8) << CameraModelName(camera.model_id);
      }
    }
  }
}

// Against SIMPLE_RADIAL's derivative by hand: pixel = f (u, v) (1 + k r^2) + c.
TEST(Camera, ProjectionJacobianIsTheLensDerivative) {
  const double f = 700, k = -0.08, u = 0.3, v = -0.2, r2 = u * u + v * v;
  Eigen::Matrix2d truth;
  truth << f * (1 + k * r2 + 2 * k * u * u), f * 2 * k * u * v, f * 2 * k * u * v, f * (1 + k * r2 + 2 * k * v * v);
  const Eigen::Matrix2d J = ProjectionJacobian(MakeCamera(kSimpleRadial, {f, 400, 300, k}), {u, v});
  EXPECT_LT((J - truth).norm(), 1e-6 * f);
  EXPECT_LT((ProjectionJacobian(MakeCamera(kPinhole, {700, 650, 401, 299}), {u, v}) -
             Eigen::Vector2d(700, 650).asDiagonal().toDenseMatrix()).norm(),
            1e-6 * f);
}

TEST(Camera, CalibrationMatrixAndUnsupportedModels) {
  Eigen::Matrix3d K;
  K << 700, 0, 400, 0, 700, 300, 0, 0, 1;
  EXPECT_EQ(CalibrationMatrix(MakeCamera(kSimpleRadial, {700, 400, 300, 0.01})), K);
  K << 700, 0, 401, 0, 600, 299, 0, 0, 1;
  EXPECT_EQ(CalibrationMatrix(MakeCamera(kPinhole, {700, 600, 401, 299})), K);
  K << 700, 0, 402, 0, 690, 298, 0, 0, 1;
  EXPECT_EQ(CalibrationMatrix(MakeCamera(kOpenCV, {700, 690, 402, 298, -0.1, 0.03, 0.001, -0.002})), K);
  const Camera fisheye = MakeCamera(kOpenCVFisheye, {700, 700, 400, 300, 0, 0, 0, 0});
  EXPECT_NE(testing::ErrorOf([&] { CalibrationMatrix(fisheye); }).find("OPENCV_FISHEYE"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { PixelToNormalized(fisheye, {1, 1}); }).find("OPENCV_FISHEYE"), std::string::npos);
}

}  // namespace
}  // namespace geodesc::colmap
