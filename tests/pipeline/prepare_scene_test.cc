// `prepare` on a rendered scene with known planes and cameras (given as its
// --sparse model, so no COLMAP runs): the stored planes give the true
// relative affine transform of two patches of a point, the wide crops hold
// the 32x32 patches in their centre, and the 32x32 patches are the same
// whether wide crops are cut or not.
#include "pipeline/prepare_scene.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>

#include "colmap/sparse_model.h"
#include "dataset/scene_dataset.h"
#include "features/patch_sampler.h"
#include "features/sift_detector.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "support/synthetic_scene.h"
#include "support/wide_crops.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

// Mild radial distortion, so that the stored Jacobians must go through the
// lens: 1.3 px at the image corners, inside prepare's 1.5 px tie to SIFT.
constexpr double kRadialK = 0.005;

// The rendered room corner as a COLMAP model: the true cameras (with the lens
// above), and one point per SIFT keypoint of view 0, cast onto the planes and
// observed where it projects in every view that sees it unoccluded.
colmap::SparseModel TrueModel(const testing::SyntheticScene& scene) {
  colmap::SparseModel model;
  const testing::SyntheticSceneOptions& o = scene.options;
  colmap::Camera camera;
  camera.camera_id = 1;
  camera.model_id = colmap::kSimpleRadial;
  camera.width = o.width;
  camera.height = o.height;
  const Eigen::Matrix3d& K = scene.views[0].K;
  camera.params = {K(0, 0), K(0, 2) + 0.5, K(1, 2) + 0.5, kRadialK};  // COLMAP's pixel centres
  model.cameras[1] = camera;
  for (size_t v = 0; v < scene.views.size(); ++v) {
    colmap::Image image;
    image.image_id = static_cast<uint32_t>(v + 1);
    image.camera_id = 1;
    image.name = scene.views[v].name;
    const Eigen::Quaterniond q(scene.views[v].R);
    image.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    image.tvec = scene.views[v].t;
    model.images[image.image_id] = image;
  }
  SiftDetectorOptions all;
  all.max_keypoints = -1;
  for (const Keypoint& kp : DetectSiftKeypoints(scene.views[0].image, all)) {
    const std::optional<Eigen::Vector3d> X = testing::RayCast(scene, 0, Eigen::Vector2d(kp.x, kp.y));
    if (!X) continue;
    colmap::Point3D point;
    point.point3D_id = static_cast<int64_t>(model.points3D.size()) + 1;
    point.xyz = *X;
    std::vector<std::pair<uint32_t, Eigen::Vector2d>> seen_at;
    for (size_t v = 0; v < scene.views.size(); ++v) {
      const testing::SyntheticView& view = scene.views[v];
      const Eigen::Vector3d h = view.K * (view.R * *X + view.t);
      const Eigen::Vector2d pinhole = h.head<2>() / h.z();
      const std::optional<Eigen::Vector3d> seen = testing::RayCast(scene, static_cast<int>(v), pinhole);
      if (!(h.z() > 0) || !seen || (*seen - *X).norm() > 1e-6) continue;  // occluded or outside
      const uint32_t id = static_cast<uint32_t>(v + 1);
      const Eigen::Vector2d xy = colmap::ProjectPoint(camera, model.images.at(id), *X);
      if (xy.x() >= 16 && xy.y() >= 16 && xy.x() < o.width - 16 && xy.y() < o.height - 16) seen_at.emplace_back(id, xy);
    }
    if (seen_at.size() < 2) continue;
    for (const auto& [id, xy] : seen_at) {
      colmap::Image& image = model.images.at(id);
      colmap::Point2D p;
      p.xy = xy;
      p.point3D_id = point.point3D_id;
      image.points2D.push_back(p);
      point.track.push_back({id, static_cast<uint32_t>(image.points2D.size() - 1)});
    }
    model.points3D[point.point3D_id] = point;
  }
  return model;
}

// The plane of the room corner X lies on (the coordinate that is 0), and how
// far X is from the other two: PCA normals are exact only where all of a
// point's neighbours share its plane.
int PlaneOf(const Eigen::Vector3d& X, double* margin) {
  int axis = 0;
  X.cwiseAbs().minCoeff(&axis);
  *margin = 1e9;
  for (int k = 0; k < 3; ++k)
    if (k != axis) *margin = std::min(*margin, X(k));
  return axis;
}

// The true local affine map from image a to image b at X, from COLMAP's own
// projection (lens included) differentiated along the plane's two axes: no
// normal, basis or Jacobian formula of the library in it.
Eigen::Matrix2d TrueRelativeAffine(const colmap::SparseModel& model, uint32_t a, uint32_t b,
                                   const Eigen::Vector3d& X, int axis) {
  const colmap::Camera& camera = model.cameras.at(1);
  auto along = [&](uint32_t id) {
    Eigen::Matrix2d J;
    const double e = 1e-4;  // m, about 0.02 px
    for (int k = 0, col = 0; k < 3; ++k) {
      if (k == axis) continue;
      const Eigen::Vector3d d = e * Eigen::Vector3d::Unit(k);
      J.col(col++) = (colmap::ProjectPoint(camera, model.images.at(id), X + d) -
                      colmap::ProjectPoint(camera, model.images.at(id), X - d)) / (2 * e);
    }
    return J;
  };
  return along(b) * along(a).inverse();
}

TEST(PrepareScene, PlanesGiveTheTrueRelativeAffineAndCropsHoldThePatches) {
  testing::ScopedTempDir dir;
  testing::SyntheticSceneOptions render;
  render.num_views = 4;
  render.arc_degrees = 40;
  const testing::SyntheticScene scene = testing::RenderRoomCorner(render);
  testing::WriteSceneImages(scene, dir / "images");
  const colmap::SparseModel model = TrueModel(scene);
  colmap::WriteSparseModel(model, dir / "sparse", colmap::ModelFormat::kBinary);

  PrepareOptions o;
  o.images = dir / "images";
  o.work = dir / "work";
  o.sparse = dir / "sparse";
  o.name = "corner";
  o.window_k = kReferenceWindowK;
  o.min_pair_matches = 8;
  const nlohmann::json summary = PrepareScene(o);
  EXPECT_EQ(summary["crop_size"], 96);
  const SceneDataset d = ReadSceneDataset(dir / "work/dataset");
  EXPECT_EQ(d.version, 2u);
  EXPECT_NEAR(d.crop_span, std::sqrt(2.0), 1e-12);
  RequirePatchGeometry(d);
  ASSERT_FALSE(d.pairs.empty());

  std::map<std::string, uint32_t> image_id;
  for (const auto& [id, image] : model.images) image_id[image.name] = id;
  double worst = 0, mean = 0, lens_effect = 0, worst_flat = 0, least_flagged = 1;
  size_t tested = 0, creased = 0;
  for (const ImagePairSet& pair : d.pairs)
    for (const Correspondence& c : pair.correspondences) {
      const PatchRecord& ra = d.records[c.patch_a];
      // The point: cast from patch a's keypoint (its exact projection, COLMAP's pixels less 0.5).
      const uint32_t a = image_id.at(d.images[ra.image]), b = image_id.at(d.images[d.records[c.patch_b].image]);
      const Eigen::Vector2d xy = colmap::PixelToNormalized(model.cameras.at(1), Eigen::Vector2d(ra.x + 0.5, ra.y + 0.5));
      const testing::SyntheticView& view = scene.views[a - 1];
      const std::optional<Eigen::Vector3d> X =
          testing::RayCast(scene, static_cast<int>(a - 1), (view.K * xy.homogeneous()).head<2>());
      ASSERT_TRUE(X.has_value());
      double margin = 0;
      const int axis = PlaneOf(*X, &margin);
      const Eigen::Matrix2d truth = TrueRelativeAffine(model, a, b, *X, axis);
      const double error = (RelativeImageAffine(d, c.patch_a, c.patch_b) - truth).norm() / truth.norm();
      const float variation = d.geometry[c.patch_a].surface_variation;
      EXPECT_EQ(variation, d.geometry[c.patch_b].surface_variation) << "one point, one plane";
      if (variation < 1e-6) worst_flat = std::max(worst_flat, error);
      if (error > 1e-3) least_flagged = std::min(least_flagged, static_cast<double>(variation));
      if (margin < 0.75) {  // near an edge of the corner: neighbours on two planes tilt the normal
        creased += variation > 1e-6;
        continue;
      }
      worst = std::max(worst, error);
      mean += error;
      ++tested;
      // The same without the lens, to show the check can see it.
      colmap::SparseModel pinhole = model;
      pinhole.cameras.at(1).params[3] = 0;
      lens_effect += (TrueRelativeAffine(pinhole, a, b, *X, axis) - truth).norm() / truth.norm();
    }
  ASSERT_GE(tested, 30u);
  std::printf("[ planes   ] %zu correspondences: relative error mean %.2g, worst %.2g; the lens alone %.2g\n", tested,
              mean / tested, worst, lens_effect / tested);
  // The Jacobians are stored as float32 (2^-24 = 6e-8 relative per entry) and
  // the relative transform takes one inverse, of condition below 10 for
  // these views; the normals fit exactly coplanar neighbours, and the truth's
  // central differences are good to ~1e-9. Measured: worst 1.3e-7.
  constexpr double kTolerance = 1e-6;
  EXPECT_LT(worst, kTolerance);
  EXPECT_GT(lens_effect / tested, 100 * kTolerance) << "the lens must matter to the check (measured 4e-4)";
  // Near the corner's edges the fitted plane is wrong (errors up to ~1 measured),
  // and its surface variation says so: every plane off by 1e-3 or more has one
  // above 1e-4 (measured: 1e-3 and up; exact planes ~1e-16).
  EXPECT_GT(creased, 0u);
  EXPECT_LT(worst_flat, kTolerance);
  EXPECT_GT(least_flagged, 1e-4);

  std::shared_ptr<PatchArray> crops = OpenWideCrops(d);
  std::vector<const uint8_t*> patches, wide;
  for (size_t i = 0; i < d.records.size(); ++i) {
    patches.push_back(d.patches->patch(i));
    wide.push_back(crops->patch(i));
  }
  // The crops are cut sharper than the patches (the frame stage's blur), so blurred to theirs first.
  EXPECT_EQ(d.crop_size, 96);
  EXPECT_NEAR(d.crop_blur, 0.75 * d.window_k * d.crop_span / d.crop_size, 1e-12);
  EXPECT_LT(d.crop_blur, 0.5 * d.level_blur);
  const double blur_px = testing::CropToPatchBlurPx(d.level_blur, d.crop_blur, d.window_k, d.crop_span, d.crop_size);
  const testing::CropAgreement agree =
      testing::MeasureCropAgreement(patches, wide, d.crop_size, d.crop_span, 3, 1.1, blur_px);
  std::printf("[ crops    ] %zu patches, mean |difference| in grey levels: centred %.2f, shifted %.2f, rescaled %.2f\n",
              patches.size(), agree.centred, agree.shifted, agree.rescaled);
  // Measured: 1.24 grey levels (two bilinear resamplings, uint8 rounding, and
  // patch and crop from different discrete levels, the Gaussian between them
  // approximate) against 7.2 shifted by 3 crop pixels and 6.5 at a span 10% off.
  EXPECT_LT(agree.centred, 2.0);
  EXPECT_GT(agree.shifted, 5 * agree.centred);
  EXPECT_GT(agree.rescaled, 5 * agree.centred);

  // Without wide crops: the same 32x32 patches and index records, planes kept, no crops.bin.
  PrepareOptions narrow = o;
  narrow.work = dir / "narrow";
  narrow.crop_size = 0;
  PrepareScene(narrow);
  EXPECT_EQ(ReadFileBytes(dir / "narrow/dataset/patches.bin"), ReadFileBytes(dir / "work/dataset/patches.bin"));
  EXPECT_FALSE(fs::exists(dir / "narrow/dataset/crops.bin"));
  const SceneDataset n = ReadSceneDataset(dir / "narrow/dataset");
  ASSERT_EQ(n.records.size(), d.records.size());
  EXPECT_EQ(std::memcmp(n.records.data(), d.records.data(), d.records.size() * sizeof(PatchRecord)), 0);
  RequirePatchGeometry(n);
  EXPECT_NE(testing::ErrorOf([&] { OpenWideCrops(n); }).find("crop size 0"), std::string::npos);

  // A scene prepared before version 2 is kept as it is, with a word in the log.
  nlohmann::json old = summary;
  old.erase("crop_size");
  old.erase("crop_span");
  WriteFileAtomic(dir / "work/dataset/summary.json", old.dump(2) + "\n");
  std::string said;
  o.log = [&](const std::string& m) { said += m + "\n"; };
  PrepareScene(o);
  EXPECT_NE(said.find("before patch planes and wide crops"), std::string::npos) << said;
}

TEST(PrepareOptions, CropSizeAndSpanAreChecked) {
  PrepareOptions o;
  o.images = "images";
  o.work = "work";
  o.Check();
  o.crop_size = 63;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("--crop-size must be 0 or even in [32, 256], got 63"),
            std::string::npos);
  o.crop_size = 0;
  o.Check();
  o.crop_span = 0.5;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("--crop-span"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
