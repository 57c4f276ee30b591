#include "evaluation/retrieval_benchmark.h"

#include <gtest/gtest.h>

#include "colmap/sparse_model.h"
#include "features/feature_file.h"
#include "retrieval/vlad.h"
#include "support/random_descriptors.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {

// Scene "a": a1 and a2 share 20 points (co-visible), a2 and a3 share 5 (not),
// a1 and a3 none. Scene "b" has no model: b1 is a distractor.
colmap::SparseModel SceneA() {
  colmap::SparseModel m;
  colmap::Camera cam = colmap::DefaultSimpleRadialCamera(100, 100);
  cam.camera_id = 1;
  m.cameras[1] = cam;
  for (uint32_t id : {1u, 2u, 3u}) {
    colmap::Image im;
    im.image_id = id;
    im.camera_id = 1;
    im.name = "a" + std::to_string(id) + ".jpg";
    m.images[id] = im;
  }
  int64_t next = 1;
  auto add_point = [&](uint32_t i, uint32_t j) {
    colmap::Point3D p;
    p.point3D_id = next++;
    for (uint32_t id : {i, j}) {
      colmap::Image& im = m.images[id];
      colmap::Point2D q;
      q.xy = {10, 10};
      q.point3D_id = p.point3D_id;
      im.points2D.push_back(q);
      p.track.push_back({id, static_cast<uint32_t>(im.points2D.size() - 1)});
    }
    m.points3D[p.point3D_id] = p;
  };
  for (int k = 0; k < 20; ++k) add_point(1, 2);
  for (int k = 0; k < 5; ++k) add_point(2, 3);
  return m;
}

TEST(RetrievalBenchmark, CountsCovisiblePairsFoundAmongScenesAndDistractors) {
  testing::ScopedTempDir dir;
  colmap::WriteSparseModel(SceneA(), dir / "a", colmap::ModelFormat::kBinary);
  // Codebook of 12 words; each image's descriptors sit on its own words, a1 and a2 on the same ones.
  VladCodebook codebook;
  codebook.centers = testing::RandomUnitRows(12, 16, 1);
  codebook.model_id = "m";
  WriteVladCodebook(dir / "c.gdv", codebook);
  std::filesystem::create_directories(dir / "features");
  auto write = [&](const std::string& name, int first_word, uint64_t seed) {
    FeatureSet f;
    f.model_id = "m";
    cv::Mat noise = 0.05f * testing::RandomUnitRows(40, 16, seed);
    for (int i = 0; i < 40; ++i) {
      cv::Mat r = codebook.centers.row(first_word + i % 4) + noise.row(i);
      f.descriptors.push_back(cv::Mat(r / cv::norm(r)));
    }
    f.keypoints.resize(40);
    WriteFeatureFile(dir / ("features/" + name + ".gdf"), f);
  };
  write("a__a1.jpg", 0, 2);
  write("a__a2.jpg", 0, 2);  // the same points seen again: VLAD aggregates residuals, so these must repeat
  write("a__a3.jpg", 4, 4);
  write("b__b1.jpg", 8, 5);
  RetrievalBenchmarkOptions o;
  o.features_dir = dir / "features";
  o.codebook = dir / "c.gdv";
  o.scene_models = {{"a", dir / "a"}};
  o.ks = {1, 3};
  RetrievalBenchmarkResult r = RunRetrievalBenchmark(o);
  EXPECT_EQ(r.images, 4u);
  EXPECT_EQ(r.scenes, 2u);
  EXPECT_EQ(r.images_without_model, 1u);
  EXPECT_EQ(r.exhaustive_pairs, 6u);
  EXPECT_EQ(r.covisible_pairs, 1u);  // a2-a3 shares only 5 points
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].covisible_found, 1u);
  EXPECT_DOUBLE_EQ(r.rows[0].recall, 1.0);
  EXPECT_EQ(r.rows[1].pairs, 6u);  // k = 3 of 4 images: every pair
  EXPECT_DOUBLE_EQ(r.rows[1].same_scene, 0.5);
  o.min_shared_points = 5;
  EXPECT_EQ(RunRetrievalBenchmark(o).covisible_pairs, 2u);
}

}  // namespace
}  // namespace geodesc
