// The whole COLMAP round trip on a rendered scene: our database writer,
// COLMAP's geometric verification and mapper, our model reader. Skipped when
// colmap is not installed.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <opencv2/features2d.hpp>

#include "colmap/colmap_runner.h"
#include "colmap/database.h"
#include "colmap/model_statistics.h"
#include "colmap/sparse_model.h"
#include "support/scoped_temp_dir.h"
#include "support/synthetic_scene.h"
#include "util/timer.h"

namespace geodesc::colmap {
namespace {

using testing::ScopedTempDir;

struct Features {
  Keypoints keypoints;
  cv::Mat descriptors;  // CV_32F, one row per keypoint
};

Features DetectSift(const cv::Mat& image) {
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(4000);
  std::vector<cv::KeyPoint> cv_keypoints;
  Features features;
  sift->detectAndCompute(image, cv::noArray(), cv_keypoints, features.descriptors);
  for (const cv::KeyPoint& k : cv_keypoints) {
    Keypoint kp;
    kp.x = k.pt.x;
    kp.y = k.pt.y;
    kp.scale = k.size / 2;
    kp.orientation = static_cast<float>(k.angle * M_PI / 180);
    kp.response = k.response;
    features.keypoints.push_back(kp);
  }
  return features;
}

// Mutual nearest neighbours (L2) that also pass Lowe's ratio test: what
// cv::BFMatcher's crossCheck plus a ratio test give, but through one matrix
// product per pair, which is ~10x faster and keeps this test short.
FeatureMatches MatchMutualRatio(const cv::Mat& d1, const cv::Mat& d2, float ratio = 0.8f) {
  using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const Matrix> a(d1.ptr<float>(), d1.rows, d1.cols);
  const Eigen::Map<const Matrix> b(d2.ptr<float>(), d2.rows, d2.cols);
  const Eigen::VectorXf na = a.rowwise().squaredNorm(), nb = b.rowwise().squaredNorm();
  const Matrix dot = a * b.transpose();
  std::vector<int> best_row(static_cast<size_t>(b.rows()), -1);
  std::vector<float> best_row_dist(static_cast<size_t>(b.rows()),
                                   std::numeric_limits<float>::max());
  std::vector<int> best_col(static_cast<size_t>(a.rows()), -1);
  std::vector<bool> passes_ratio(static_cast<size_t>(a.rows()), false);
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    float first = std::numeric_limits<float>::max(), second = first;
    for (Eigen::Index j = 0; j < b.rows(); ++j) {
      const float d = na(i) + nb(j) - 2 * dot(i, j);  // squared distance
      if (d < first) {
        second = first;
        first = d;
        best_col[i] = static_cast<int>(j);
      } else if (d < second) {
        second = d;
      }
      if (d < best_row_dist[j]) {
        best_row_dist[j] = d;
        best_row[j] = static_cast<int>(i);
      }
    }
    passes_ratio[i] = first < ratio * ratio * second;
  }
  FeatureMatches matches;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const int j = best_col[i];
    if (j >= 0 && passes_ratio[i] && best_row[j] == i) {
      matches.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(j)});
    }
  }
  return matches;
}

TEST(ColmapEndToEnd, ReconstructsSyntheticRoomCorner) {
  if (FindColmapOrEmpty().empty())
    GTEST_SKIP() << "colmap not on PATH: end-to-end COLMAP test skipped";
  ScopedTempDir dir;
  Timer timer;
  const testing::SyntheticScene scene = testing::RenderRoomCorner();
  const int n = static_cast<int>(scene.views.size());
  testing::WriteSceneImages(scene, dir / "images");
  const double render_s = timer.Seconds();

  timer.Restart();
  std::vector<Features> features;
  for (const testing::SyntheticView& view : scene.views) {
    features.push_back(DetectSift(view.image));
    EXPECT_GT(features.back().keypoints.size(), 2000u) << view.name;
  }
  const double sift_s = timer.Seconds();

  timer.Restart();
  const std::string db_path = dir / "database.db";
  std::vector<uint32_t> image_ids;
  size_t num_pairs = 0;
  {
    Database db = Database::Create(db_path);
    Transaction transaction(db);
    for (int i = 0; i < n; ++i) {
      const cv::Mat& image = scene.views[i].image;
      const uint32_t camera_id = db.AddCamera(DefaultSimpleRadialCamera(image.cols, image.rows));
      image_ids.push_back(db.AddImage(scene.views[i].name, camera_id));
      db.WriteKeypoints(image_ids[i], features[i].keypoints);
      cv::Mat bytes;
      features[i].descriptors.convertTo(bytes,
                                        CV_8U);  // OpenCV's SIFT is already on a 0..255 scale
      db.WriteDescriptors(image_ids[i], bytes.ptr<uint8_t>(), bytes.rows, bytes.cols);
    }
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const FeatureMatches matches =
            MatchMutualRatio(features[i].descriptors, features[j].descriptors);
        if (matches.size() < 15) continue;
        // Stored from the later image, to exercise the column swap.
        FeatureMatches reversed;
        for (const FeatureMatch& m : matches) reversed.push_back({m[1], m[0]});
        db.WriteMatches(image_ids[j], image_ids[i], reversed);
        ++num_pairs;
      }
    }
    transaction.Commit();
    WriteMatchedPairsFile(db, dir / "pairs.txt");
  }
  const double match_s = timer.Seconds();
  EXPECT_GE(num_pairs, static_cast<size_t>(n - 1));

  timer.Restart();
  ColmapRunner runner(dir / "logs");
  runner.MatchesImporter(db_path, dir / "pairs.txt");
  const double verify_s = timer.Seconds();
  {
    Database db = Database::Open(db_path, true);
    EXPECT_GE(db.NumVerifiedImagePairs(), n - 1);
    const TwoViewGeometry g = db.ReadTwoViewGeometry(image_ids[0], image_ids[1]);
    EXPECT_GT(g.inlier_matches.size(), 100u);
    EXPECT_NE(g.config, kUndefined);
  }

  timer.Restart();
  const std::vector<std::string> models = runner.Mapper(db_path, dir / "images", dir / "sparse");
  const double mapper_s = timer.Seconds();
  ASSERT_FALSE(models.empty()) << "mapper reconstructed nothing; see " << dir / "logs/mapper.log";
  const LargestModel largest = FindLargestModel(models);
  const ModelStatistics& stats = largest.statistics;
  std::printf(
      "[ timing   ] render %.2f s, SIFT %.2f s, match+db %.2f s, verify %.2f s, mapper %.2f s\n",
      render_s, sift_s, match_s, verify_s, mapper_s);
  std::printf(
      "[ model    ] %zu sub-models; largest: %zu images, %zu points, %zu observations, "
      "track %.2f, error %.3f px\n",
      models.size(), stats.num_registered_images, stats.num_points3D, stats.num_observations,
      stats.mean_track_length, stats.mean_reprojection_error);
  EXPECT_GE(stats.num_registered_images, static_cast<size_t>(n - 1));
  EXPECT_GE(stats.num_points3D, 500u);
  EXPECT_LT(stats.mean_reprojection_error, 1.0);
  EXPECT_GT(stats.mean_track_length, 2.5);

  // The recovered camera centres match the true ones up to a similarity.
  Eigen::Matrix3Xd estimated(3, 0), truth(3, 0);
  for (const auto& [id, image] : largest.model.images) {
    for (int i = 0; i < n; ++i) {
      if (scene.views[i].name != image.name) continue;
      estimated.conservativeResize(3, estimated.cols() + 1);
      truth.conservativeResize(3, truth.cols() + 1);
      estimated.col(estimated.cols() - 1) = CameraCenter(image);
      truth.col(truth.cols() - 1) = scene.views[i].Center();
    }
  }
  ASSERT_GE(truth.cols(), 3);
  const Eigen::Matrix4d T = Eigen::umeyama(estimated, truth, true);
  double max_error = 0;
  for (int c = 0; c < truth.cols(); ++c) {
    const Eigen::Vector3d aligned =
        T.topLeftCorner<3, 3>() * estimated.col(c) + T.topRightCorner<3, 1>();
    max_error = std::max(max_error, (aligned - truth.col(c)).norm());
  }
  std::printf(
      "[ model    ] camera centres within %.4f m of the truth (cameras 3.6 m from the corner)\n",
      max_error);
  EXPECT_LT(max_error, 0.05);
  // Self-calibration finds the true focal length from COLMAP's 1.2 * 640 guess.
  for (const auto& [id, camera] : largest.model.cameras) {
    EXPECT_NEAR(camera.params[0], scene.options.focal, 0.05 * scene.options.focal)
        << "camera " << id;
  }

  // Every observation reprojects close to its keypoint.
  double worst = 0;
  for (const auto& [id, point] : largest.model.points3D) {
    for (const TrackElement& element : point.track) {
      const Image& image = largest.model.images.at(element.image_id);
      const Eigen::Vector2d projected =
          ProjectPoint(largest.model.cameras.at(image.camera_id), image, point.xyz);
      worst = std::max(worst, (projected - image.points2D[element.point2D_idx].xy).norm());
    }
  }
  EXPECT_LT(worst, 8.0);  // the mapper's filter_max_reproj_error is 4 px
}

}  // namespace
}  // namespace geodesc::colmap

namespace geodesc::colmap {
namespace {

// Sampson distance of a correspondence under F (x2^T F x1 = 0), in pixels.
double Sampson(const Eigen::Matrix3d& F, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2) {
  const Eigen::Vector3d x1(p1.x(), p1.y(), 1), x2(p2.x(), p2.y(), 1);
  const Eigen::Vector3d Fx1 = F * x1, Ftx2 = F.transpose() * x2;
  const double e = x2.dot(Fx1);
  return std::sqrt(e * e / (Fx1.head<2>().squaredNorm() + Ftx2.head<2>().squaredNorm()));
}

// Our reader on a database that COLMAP's own SIFT pipeline filled: its
// 6-column keypoints, 128-byte descriptors, and verified geometries whose F
// must hold for the inliers in whichever order we ask for the pair.
TEST(ColmapEndToEnd, ReadsColmapsOwnSiftDatabase) {
  if (FindColmapOrEmpty().empty())
    GTEST_SKIP() << "colmap not on PATH: COLMAP SIFT baseline test skipped";
  ScopedTempDir dir;
  testing::SyntheticSceneOptions options;
  options.num_views = 3;
  options.arc_degrees = 14;
  testing::WriteSceneImages(testing::RenderRoomCorner(options), dir / "images");
  ColmapRunner runner(dir / "logs");
  const std::string db_path = dir / "sift.db";
  runner.FeatureExtractor(db_path, dir / "images", {"--SiftExtraction.max_num_features", "2000"});
  runner.ExhaustiveMatcher(db_path);

  Database db = Database::Open(db_path, true);
  const std::vector<DatabaseImage> images = db.ReadImages();
  ASSERT_EQ(images.size(), 3u);
  const std::vector<Camera> cameras = db.ReadCameras();
  ASSERT_EQ(cameras.size(), 3u);  // one per image by default
  EXPECT_EQ(cameras[0].model_id, kSimpleRadial);
  EXPECT_EQ(cameras[0].params, DefaultSimpleRadialCamera(640, 480).params);
  for (const DatabaseImage& image : images) {
    const Keypoints keypoints = db.ReadKeypoints(image.image_id);
    const DescriptorMatrix descriptors = db.ReadDescriptors(image.image_id);
    EXPECT_GT(keypoints.size(), 500u);
    EXPECT_EQ(descriptors.rows, static_cast<int>(keypoints.size()));
    EXPECT_EQ(descriptors.cols, 128);
    for (const Keypoint& kp : keypoints) {
      ASSERT_TRUE(kp.x >= -0.5f && kp.x < 640 && kp.y >= -0.5f && kp.y < 480 && kp.scale > 0.5f);
    }
  }
  EXPECT_EQ(db.NumRows(DatabaseTable::kMatches), 3);
  ASSERT_EQ(db.NumVerifiedImagePairs(), 3);

  for (const ImagePairInfo& pair : db.ListTwoViewGeometries()) {
    for (const bool reversed : {false, true}) {
      const uint32_t id1 = reversed ? pair.image_id2 : pair.image_id1;
      const uint32_t id2 = reversed ? pair.image_id1 : pair.image_id2;
      const TwoViewGeometry g = db.ReadTwoViewGeometry(id1, id2);
      ASSERT_GT(g.inlier_matches.size(), 100u);
      const Keypoints k1 = db.ReadKeypoints(id1), k2 = db.ReadKeypoints(id2);
      double sum = 0;
      for (const FeatureMatch& m : g.inlier_matches) {
        ASSERT_LT(m[0], k1.size());
        ASSERT_LT(m[1], k2.size());
        // COLMAP's F works in its pixel convention (+0.5).
        sum += Sampson(g.F, {k1[m[0]].x + 0.5, k1[m[0]].y + 0.5},
                       {k2[m[1]].x + 0.5, k2[m[1]].y + 0.5});
      }
      EXPECT_LT(sum / g.inlier_matches.size(), 1.0) << "pair " << id1 << "-" << id2;
    }
  }
}

}  // namespace
}  // namespace geodesc::colmap
