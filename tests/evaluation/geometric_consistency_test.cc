// Distances to the true epipolar lines: exact observations give none, a
// moved one is found in its track and among the verified matches, and a
// reconstruction of scaled images is refused.
#include "evaluation/geometric_consistency.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "support/error_of.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {

// Three cameras on a line looking down +z, 1000 x 800 pixels.
std::map<std::string, GroundTruthCamera> Truth() {
  std::map<std::string, GroundTruthCamera> truth;
  for (int i = 0; i < 3; ++i) {
    GroundTruthCamera c;
    c.K << 900, 0, 500, 0, 900, 400, 0, 0, 1;
    c.R_world_to_camera = Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
    c.center = Eigen::Vector3d(0.5 * i, 0.1 * i, 0);
    c.width = 1000;
    c.height = 800;
    truth["im" + std::to_string(i) + ".png"] = c;
  }
  return truth;
}

Eigen::Vector2d Project(const GroundTruthCamera& c, const Eigen::Vector3d& X) {
  const Eigen::Vector3d x = c.K * (c.R_world_to_camera * (X - c.center));
  return x.hnormalized();
}

colmap::Camera CameraOfSize(int width, int height) {
  colmap::Camera camera = colmap::DefaultSimpleRadialCamera(width, height);
  camera.camera_id = 1;
  return camera;
}

// 50 points seen by all three images; point 7's observation in im2 is moved 20 px up.
struct Scene {
  std::map<std::string, GroundTruthCamera> truth = Truth();
  std::vector<Eigen::Vector3d> points;
  std::vector<std::vector<Eigen::Vector2d>> pixels;  // [image][point], OpenCV convention
  Scene() {
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-2, 2), depth(6, 12);
    for (int p = 0; p < 50; ++p) points.emplace_back(u(rng), u(rng), depth(rng));
    for (int i = 0; i < 3; ++i) {
      pixels.emplace_back();
      for (const Eigen::Vector3d& X : points) pixels.back().push_back(Project(truth.at(Name(i)), X));
    }
    pixels[2][7].y() -= 20;
  }
  static std::string Name(int i) { return "im" + std::to_string(i) + ".png"; }
  colmap::SparseModel Model(int width) const {
    colmap::SparseModel m;
    m.cameras[1] = CameraOfSize(width, width * 4 / 5);
    for (int i = 0; i < 3; ++i) {
      colmap::Image image;
      image.image_id = static_cast<uint32_t>(i + 1);
      image.camera_id = 1;
      image.name = Name(i);
      for (size_t p = 0; p < points.size(); ++p)
        image.points2D.push_back({pixels[i][p] + Eigen::Vector2d(0.5, 0.5), static_cast<int64_t>(p + 1)});
      m.images[image.image_id] = image;
    }
    for (size_t p = 0; p < points.size(); ++p) {
      colmap::Point3D point;
      point.point3D_id = static_cast<int64_t>(p + 1);
      point.xyz = points[p];
      for (uint32_t i = 1; i <= 3; ++i) point.track.push_back({i, static_cast<uint32_t>(p)});
      m.points3D[point.point3D_id] = point;
    }
    return m;
  }
};

TEST(GeometricConsistency, FindsTheMovedObservationInItsTrack) {
  const Scene s;
  const TrackConsistency t = ModelTrackConsistency(s.Model(1000), s.truth, GeometricConsistencyOptions{});
  EXPECT_EQ(t.points, 50u);
  EXPECT_EQ(t.observation_pairs.count, 150u);
  EXPECT_LT(t.observation_pairs.median_px, 1e-6);
  // Point 7: its two pairs with im2 are off (by less than 20 px: the shift is not across the line).
  ASSERT_EQ(t.points_above.size(), 3u);
  EXPECT_DOUBLE_EQ(t.points_above[2], 1.0 / 50);
  EXPECT_DOUBLE_EQ(t.observation_pairs.fraction_above[2], 2.0 / 150);
  EXPECT_EQ(t.ToJson()["points_above_px"]["4"].get<double>(), 1.0 / 50);
}

TEST(GeometricConsistency, VerifiedMatchesOfADatabase) {
  const Scene s;
  testing::ScopedTempDir tmp;
  colmap::Database db = colmap::Database::Create(tmp.path() + "/d.db");
  db.AddCamera(CameraOfSize(1000, 800));
  for (int i = 0; i < 3; ++i) {
    db.AddImage(Scene::Name(i), 1, static_cast<uint32_t>(i + 1));
    Keypoints k;
    for (const Eigen::Vector2d& x : s.pixels[i]) {
      Keypoint p;
      p.x = static_cast<float>(x.x());
      p.y = static_cast<float>(x.y());
      k.push_back(p);
    }
    db.WriteKeypoints(static_cast<uint32_t>(i + 1), k);
  }
  colmap::TwoViewGeometry g;
  g.config = colmap::kUncalibrated;
  for (uint32_t p = 0; p < 50; ++p) g.inlier_matches.push_back({p, p});
  db.WriteTwoViewGeometry(1, 3, g);  // im0 - im2: point 7 is off
  db.WriteTwoViewGeometry(1, 2, g);
  const EpipolarErrors e = VerifiedMatchConsistency(db, s.truth, GeometricConsistencyOptions{});
  EXPECT_EQ(e.count, 100u);
  EXPECT_DOUBLE_EQ(e.fraction_above[2], 1.0 / 100);
  EXPECT_LT(e.median_px, 1e-3);  // float keypoints
}

TEST(GeometricConsistency, ClearErrors) {
  const Scene s;
  EXPECT_NE(testing::ErrorOf([&] { ModelTrackConsistency(s.Model(500), s.truth, GeometricConsistencyOptions{}); })
                .find("scaled images cannot be compared"),
            std::string::npos);
  GeometricConsistencyOptions bad;
  bad.thresholds_px = {0};
  EXPECT_THROW(bad.Check(), Error);
  EXPECT_NE(testing::ErrorOf([&] { ModelTrackConsistency(s.Model(1000), {}, GeometricConsistencyOptions{}); })
                .find("no 3D point"),
            std::string::npos);
}

}  // namespace
}  // namespace geodesc
