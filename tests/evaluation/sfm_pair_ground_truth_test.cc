// The SfM pairs' ground truth: pair choice from co-visibility, the epipolar
// check through distorted cameras, and the ratio benchmark's "sfm" data set
// on rendered views with their true poses (and with poses that are wrong).
#include "evaluation/sfm_pair_ground_truth.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "colmap/camera.h"
#include "describe/sift_descriptor.h"
#include "evaluation/ratio_benchmark.h"
#include "features/sift_detector.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "support/synthetic_scene.h"

namespace geodesc {
namespace {

colmap::Camera MakeCamera(uint32_t id, int model_id, int width, int height, std::vector<double> params) {
  colmap::Camera camera;
  camera.camera_id = id;
  camera.model_id = model_id;
  camera.width = width;
  camera.height = height;
  camera.params = std::move(params);
  return camera;
}

colmap::Image PosedImage(uint32_t id, const Eigen::Matrix3d& R, const Eigen::Vector3d& t, uint32_t camera_id) {
  colmap::Image image;
  image.image_id = id;
  image.camera_id = camera_id;
  image.name = "view_" + std::to_string(id) + ".png";
  const Eigen::Quaterniond q(R);
  image.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  image.tvec = t;
  return image;
}

Eigen::Matrix3d RotationY(double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

// Adds a 3D point seen by the given images (their points2D get an entry each).
void AddPoint(colmap::SparseModel* model, const Eigen::Vector3d& X, const std::vector<uint32_t>& images) {
  colmap::Point3D p;
  p.point3D_id = static_cast<int64_t>(model->points3D.size()) + 1;
  p.xyz = X;
  for (uint32_t id : images) {
    colmap::Image& image = model->images.at(id);
    colmap::Point2D p2;
    p2.xy = colmap::ProjectPoint(model->cameras.at(image.camera_id), image, X);
    p2.point3D_id = p.point3D_id;
    image.points2D.push_back(p2);
    p.track.push_back({id, static_cast<uint32_t>(image.points2D.size() - 1)});
  }
  model->points3D[p.point3D_id] = p;
}

TEST(SfmPairs, SpreadOverSharedPoints) {
  colmap::SparseModel model;
  model.cameras[1] = MakeCamera(1, colmap::kSimplePinhole, 640, 480, {500, 320, 240});
  for (uint32_t id = 1; id <= 4; ++id) model.images[id] = PosedImage(id, RotationY(0), {0.1 * id, 0, 0}, 1);
  // Pairs (1,2): 5 points, (2,3): 4, (3,4): 3, (1,4): 1 (below the minimum of 2).
  for (int k = 0; k < 5; ++k) AddPoint(&model, {0.1 * k, 0, 5}, {1, 2});
  for (int k = 0; k < 4; ++k) AddPoint(&model, {0.1 * k, 0.1, 5}, {2, 3});
  for (int k = 0; k < 3; ++k) AddPoint(&model, {0.1 * k, 0.2, 5}, {3, 4});
  AddPoint(&model, {0, 0.3, 5}, {1, 4});
  std::vector<SfmPair> all = SelectSfmPairs(model, 10, 2);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].image_a, 1u);
  EXPECT_EQ(all[0].image_b, 2u);
  EXPECT_EQ(all[0].shared_points, 5);
  EXPECT_EQ(all[2].shared_points, 3);
  // Two of three: both ends of the list.
  std::vector<SfmPair> two = SelectSfmPairs(model, 2, 2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].shared_points, 5);
  EXPECT_EQ(two[1].shared_points, 3);
  EXPECT_NE(testing::ErrorOf([&] { SelectSfmPairs(model, 0, 2); }).find("at least 1"), std::string::npos);
}

// True correspondences through two distorted cameras lie on the epipolar
// lines; a keypoint of another 3D point does not.
TEST(SfmEpipolarJudge, TrueCorrespondencesThroughDistortion) {
  colmap::SparseModel model;
  const colmap::Camera camera = MakeCamera(1, colmap::kRadial, 800, 600, {650, 400, 300, -0.12, 0.03});
  model.cameras[1] = camera;
  model.images[1] = PosedImage(1, RotationY(0), {0, 0, 0}, 1);
  model.images[2] = PosedImage(2, RotationY(-15), {1.2, 0.1, 0.2}, 1);
  const SfmEpipolarJudge judge(model, 1, 2);
  auto keypoint = [&](uint32_t id, const Eigen::Vector3d& X) {  // OpenCV convention
    return Eigen::Vector2d(colmap::ProjectPoint(camera, model.images.at(id), X) - Eigen::Vector2d(0.5, 0.5));
  };
  double worst_true = 0, best_wrong = 1e9;
  for (double x = -1.5; x <= 1.5; x += 0.5) {
    for (double y = -1; y <= 1; y += 0.5) {
      const Eigen::Vector3d X(x, y, 6 + x), other(-x, y + 0.7, 4);
      worst_true = std::max(worst_true, judge.Distance(keypoint(1, X), keypoint(2, X)));
      best_wrong = std::min(best_wrong, judge.Distance(keypoint(1, X), keypoint(2, other)));
    }
  }
  EXPECT_LT(worst_true, 1e-4);
  EXPECT_GT(best_wrong, 3.0);
  EXPECT_NE(testing::ErrorOf([&] { SfmEpipolarJudge(model, 1, 9); }).find("no image with id 9"), std::string::npos);
}

// The rendered room corner as a reconstruction: each view's camera and pose,
// and points cast from a grid of each view's pixels, seen by every view they
// project into. `wrong_poses` gives each image the next view's pose.
void WriteReconstruction(const testing::SyntheticScene& scene, const std::string& dir, bool wrong_poses) {
  colmap::SparseModel model;
  const int n = static_cast<int>(scene.views.size());
  for (int v = 0; v < n; ++v) {
    const testing::SyntheticView& view = scene.views[v];
    const testing::SyntheticView& pose = scene.views[wrong_poses ? (v + 1) % n : v];
    // COLMAP's principal point is half a pixel from OpenCV's.
    model.cameras[v + 1] = MakeCamera(v + 1, colmap::kPinhole, view.image.cols, view.image.rows,
                                      {view.K(0, 0), view.K(1, 1), view.K(0, 2) + 0.5, view.K(1, 2) + 0.5});
    colmap::Image image = PosedImage(v + 1, pose.R, pose.t, v + 1);
    image.name = view.name;
    model.images[v + 1] = image;
  }
  for (int v = 0; v < n; ++v) {
    for (double y = 20; y < scene.views[v].image.rows; y += 60) {
      for (double x = 20; x < scene.views[v].image.cols; x += 60) {
        const auto X = testing::RayCast(scene, v, {x, y});
        if (!X) continue;
        std::vector<uint32_t> seen;
        for (int w = 0; w < n; ++w) {
          const testing::SyntheticView& o = scene.views[w];
          const Eigen::Vector3d c = o.R * *X + o.t;
          const Eigen::Vector3d p = o.K * c;
          if (c.z() > 0 && p.x() / p.z() >= 0 && p.y() / p.z() >= 0 && p.x() / p.z() < o.image.cols &&
              p.y() / p.z() < o.image.rows)
            seen.push_back(w + 1);
        }
        if (seen.size() >= 2) AddPoint(&model, *X, seen);
      }
    }
  }
  colmap::WriteSparseModel(model, dir, colmap::ModelFormat::kBinary);
}

double PrecisionAt(const std::vector<RatioSample>& samples, double ratio) {
  return PrecisionCurve(samples, {ratio})[0].precision;
}

TEST(RatioBenchmark, SfmPairsOfARenderedScene) {
  testing::SyntheticSceneOptions o;
  o.num_views = 4;
  const testing::SyntheticScene scene = testing::RenderRoomCorner(o);
  testing::ScopedTempDir tmp;
  testing::WriteSceneImages(scene, tmp.path() + "/images");
  WriteReconstruction(scene, tmp.path() + "/true", false);
  WriteReconstruction(scene, tmp.path() + "/wrong", true);
  auto describe = [](const cv::Mat& gray) {
    FeatureSet f;
    f.image_width = gray.cols;
    f.image_height = gray.rows;
    SiftDetectorOptions d;
    d.max_keypoints = 800;
    f.keypoints = DetectSiftKeypoints(gray, d);
    f.descriptors = ComputeSiftDescriptors(gray, f.keypoints, false);
    f.kind = DescriptorKind::kSift;
    return f;
  };
  RatioBenchmarkOptions options;
  options.sfm_pairs = 4;
  options.sfm_min_shared = 10;
  options.sfm_scenes = {{"room", tmp.path() + "/images", tmp.path() + "/true"}};
  auto truth = CollectRatioBenchmark(options, describe);
  ASSERT_EQ(truth.count("sfm room"), 1u);
  const std::vector<RatioSample>& right = truth.at("sfm room").samples;
  ASSERT_GT(right.size(), 300u);
  EXPECT_EQ(truth.at("sfm room").image_pairs, 4);  // the cap: 6 pairs of 4 views share 10 points
  EXPECT_GT(PrecisionAt(right, 0.8), 0.8);
  // The same matches judged against the wrong poses are mostly "wrong".
  options.sfm_scenes = {{"room", tmp.path() + "/images", tmp.path() + "/wrong"}};
  const std::vector<RatioSample> wrong = CollectRatioBenchmark(options, describe).at("sfm room").samples;
  EXPECT_LT(PrecisionAt(wrong, 0.8), 0.5);
  // An image whose size is not the reconstruction's is refused.
  cv::imwrite(tmp.path() + "/images/" + scene.views[0].name, cv::Mat(100, 100, CV_8U, cv::Scalar(128)));
  options.sfm_scenes = {{"room", tmp.path() + "/images", tmp.path() + "/true"}};
  EXPECT_NE(testing::ErrorOf([&] { CollectRatioBenchmark(options, describe); }).find("but the reconstruction's camera"),
            std::string::npos);
}

}  // namespace
}  // namespace geodesc
