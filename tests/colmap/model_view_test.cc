#include "colmap/model_view.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

namespace geodesc::colmap {
namespace {

// A camera at `centre` looking along `forward`, its image y axis (down) along `down`.
Image CameraAt(uint32_t id, const Eigen::Vector3d& centre, const Eigen::Vector3d& forward,
               const Eigen::Vector3d& down) {
  Eigen::Matrix3d R;  // world to camera: rows are the camera's x, y, z axes
  R.row(2) = forward.normalized();
  R.row(1) = (down - down.dot(R.row(2).transpose()) * R.row(2).transpose()).normalized();
  R.row(0) = R.row(1).cross(R.row(2));
  const Eigen::Quaterniond q(R);
  Image image;
  image.image_id = id;
  image.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  image.tvec = -R * centre;
  return image;
}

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

// A flat scene scanned around: green points on a disc in the ground plane
// (COLMAP's y points down), eight cameras on a ring looking at its centre.
SparseModel Ring() {
  SparseModel m;
  int64_t id = 1;
  for (int i = 0; i < 300; ++i) {
    const double r = std::sqrt((i + 0.5) / 300.0), t = 2.39996 * i;  // a sunflower disc
    Point3D p;
    p.point3D_id = id;
    p.xyz = Eigen::Vector3d(r * std::cos(t), 0.05 * std::sin(7.0 * i), r * std::sin(t));
    p.rgb = {0, 170, 0};
    m.points3D[id++] = p;
  }
  Camera camera = DefaultSimpleRadialCamera(640, 480);
  camera.camera_id = 1;
  m.cameras[1] = camera;
  for (uint32_t k = 0; k < 8; ++k) {
    const double t = 2 * M_PI * k / 8;
    const Eigen::Vector3d c(3 * std::cos(t), 0, 3 * std::sin(t));
    Image image = CameraAt(k + 1, c, -c, Eigen::Vector3d::UnitY());
    image.camera_id = 1;
    m.images[k + 1] = image;
  }
  return m;
}

int CountColour(const cv::Mat& img, cv::Vec3b bgr) {
  int n = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) n += img.at<cv::Vec3b>(r, c) == bgr;
  return n;
}

// Red-ish: the cameras' colour or its tint over the white background.
bool CameraTinted(const cv::Mat& img, const cv::Point2d& p) {
  const cv::Vec3b c = img.at<cv::Vec3b>(cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))));
  return c[2] > c[1] + 30 && c[2] > c[0] + 30;
}

// Where GEODESC_MODEL_VIEW_DIR is set, the pictures are kept there to be looked at.
void Keep(const cv::Mat& img, const std::string& name) {
  if (const char* dir = std::getenv("GEODESC_MODEL_VIEW_DIR")) cv::imwrite(std::string(dir) + "/" + name, img);
}

TEST(ModelView, DrawsTheWallFromTheFrontAndTheCameras) {
  const SparseModel wall = Wall();
  cv::Mat img = DrawModelView(wall, 400, "wall");
  Keep(img, "wall.png");
  ASSERT_EQ(img.size(), cv::Size(400, 400));
  // The wall's two largest directions are x and y: seen from the front, its 800
  // points land apart as small discs (a side view would stack them on a line).
  EXPECT_GT(CountColour(img, cv::Vec3b(0, 0, 255)), 4 * 700);
  // The wall spans 4 x 2: wider than high on the canvas.
  int top = img.rows, bottom = 0, left = img.cols, right = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c)
      if (img.at<cv::Vec3b>(r, c) == cv::Vec3b(0, 0, 255)) {
        top = std::min(top, r); bottom = std::max(bottom, r);
        left = std::min(left, c); right = std::max(right, c);
      }
  EXPECT_NEAR(static_cast<double>(right - left) / (bottom - top), 2.0, 0.2);
  // Seen from the cameras' side with their up (-y) at the top: x to the right.
  const ModelView view = ChooseModelView(wall, 400);
  EXPECT_FALSE(view.from_above);
  EXPECT_NE(view.Describe().find("side view"), std::string::npos) << view.Describe();
  EXPECT_GT(view.up.dot(-Eigen::Vector3d::UnitY()), 0.99);
  EXPECT_GT(view.right.dot(Eigen::Vector3d::UnitX()), 0.99);
  EXPECT_GT(view.Toward().dot(-Eigen::Vector3d::UnitZ()), 0.99);
  // Both cameras are drawn, at their centres.
  for (const auto& [id, image] : wall.images) EXPECT_TRUE(CameraTinted(img, view.Pixel(CameraCenter(image)))) << id;
  // The caption: dark text in the band above the scene.
  EXPECT_GT(cv::countNonZero(img.rowRange(0, 40).reshape(1) < 100), 100);
}

TEST(ModelView, SceneScannedAroundIsSeenFromAboveWithCamerasPointingInwards) {
  const SparseModel ring = Ring();
  cv::Mat img = DrawModelView(ring, 500, "ring");
  Keep(img, "ring.png");
  const ModelView view = ChooseModelView(ring, 500);
  EXPECT_TRUE(view.from_above);
  EXPECT_NE(view.Describe().find("top view"), std::string::npos) << view.Describe();
  EXPECT_GT(view.Toward().dot(-Eigen::Vector3d::UnitY()), 0.99);  // from above: the cameras' up side
  ASSERT_GT(view.frustum_depth, 0);
  // Each camera's pyramid lies ahead of its centre, where it looks, not behind it.
  for (const auto& [id, image] : ring.images) {
    const Eigen::Vector3d c = CameraCenter(image), forward = -c.normalized();
    EXPECT_TRUE(CameraTinted(img, view.Pixel(c))) << id;
    EXPECT_TRUE(CameraTinted(img, view.Pixel(c + 0.6 * view.frustum_depth * forward))) << id;
    EXPECT_FALSE(CameraTinted(img, view.Pixel(c - 0.6 * view.frustum_depth * forward))) << id;
  }
  // Every point is a disc of several pixels.
  EXPECT_GT(CountColour(img, cv::Vec3b(0, 170, 0)), 4 * 300);
  // The same picture every time.
  EXPECT_EQ(cv::norm(img, DrawModelView(ring, 500, "ring"), cv::NORM_INF), 0);
}

TEST(ModelView, PalePointsAreDarkenedToShowOnWhite) {
  SparseModel ring = Ring();
  for (auto& [id, p] : ring.points3D) p.rgb = {250, 250, 235};
  cv::Mat img = DrawModelView(ring, 500, "pale");
  const ModelView view = ChooseModelView(ring, 500);
  const cv::Vec3b c = img.at<cv::Vec3b>(cv::Point(view.Pixel(ring.points3D.at(1).xyz)));
  EXPECT_LT(0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2], 175.0);
  EXPECT_GT(c[2], c[0]);  // still yellowish: darkened, not greyed
}

TEST(ModelView, EmptyModelIsABlankCanvasWithItsCaption) {
  cv::Mat img = DrawModelView(SparseModel{}, 300, "empty");
  EXPECT_EQ(img.size(), cv::Size(300, 300));
  EXPECT_EQ(CountColour(img.rowRange(60, 300), cv::Vec3b(255, 255, 255)), 240 * 300);
  EXPECT_GT(cv::countNonZero(img.rowRange(0, 30).reshape(1) < 100), 20);
}

}  // namespace
}  // namespace geodesc::colmap
