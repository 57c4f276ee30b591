#include "evaluation/camera_accuracy.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <random>

#include "evaluation/ground_truth_cameras.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {

Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

std::map<std::string, CameraPose> TruthOnArc(int n, std::mt19937& rng) {
  std::map<std::string, CameraPose> truth;
  for (int i = 0; i < n; ++i) {
    const double a = 0.3 * i;
    truth["im" + std::to_string(i)] = {RandomRotation(rng), Eigen::Vector3d(10 * std::cos(a), 10 * std::sin(a), 0.5 * i)};
  }
  return truth;
}

// The reconstruction's frame: X_est = s R X_gt + t. Poses transform as
// C_est = s R C_gt + t and R_w2c_est = R_w2c_gt R^T.
std::map<std::string, CameraPose> InOtherFrame(const std::map<std::string, CameraPose>& truth, double s,
                                               const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  std::map<std::string, CameraPose> est;
  for (const auto& [name, p] : truth) est[name] = {p.R_world_to_camera * R.transpose(), s * R * p.center + t};
  return est;
}

TEST(CameraAccuracy, ExactUpToASimilarityGivesZeroError) {
  std::mt19937 rng(3);
  auto truth = TruthOnArc(8, rng);
  auto est = InOtherFrame(truth, 0.37, RandomRotation(rng), Eigen::Vector3d(4, -2, 9));
  CameraAccuracy acc = EvaluateCameraAccuracy(est, truth);
  EXPECT_EQ(acc.evaluated_images, 8u);
  EXPECT_NEAR(acc.scale, 1 / 0.37, 1e-9);
  EXPECT_LT(acc.max_position_error, 1e-9);
  EXPECT_LT(acc.max_rotation_error_deg, 1e-5);
}

TEST(CameraAccuracy, MeasuresAKnownPerturbation) {
  std::mt19937 rng(5);
  auto truth = TruthOnArc(9, rng);
  auto est = InOtherFrame(truth, 2.0, RandomRotation(rng), Eigen::Vector3d(1, 2, 3));
  // Turn one camera by 2 degrees about its optical axis: only its rotation error changes.
  CameraPose& p = est["im4"];
  p.R_world_to_camera = Eigen::AngleAxisd(2.0 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                        p.R_world_to_camera;
  CameraAccuracy acc = EvaluateCameraAccuracy(est, truth);
  EXPECT_NEAR(acc.max_rotation_error_deg, 2.0, 1e-6);
  EXPECT_LT(acc.median_rotation_error_deg, 1e-5);
  EXPECT_LT(acc.max_position_error, 1e-9);
}

TEST(CameraAccuracy, AbsorbsATranslationAndCountsUnregisteredImages) {
  std::mt19937 rng(8);
  auto truth = TruthOnArc(3, rng);
  // An exact copy with every centre moved by 0.1 along z: the alignment absorbs it.
  auto est = truth;
  for (auto& [name, p] : est) p.center.z() += 0.1;
  EXPECT_LT(EvaluateCameraAccuracy(est, truth).max_position_error, 1e-9);
  // Unregistered images are not evaluated but counted in the ground truth.
  truth["extra"] = truth.begin()->second;
  CameraAccuracy acc = EvaluateCameraAccuracy(est, truth);
  EXPECT_EQ(acc.ground_truth_images, 4u);
  EXPECT_EQ(acc.evaluated_images, 3u);
}

TEST(CameraAccuracy, NeedsThreeImages) {
  std::mt19937 rng(1);
  auto truth = TruthOnArc(2, rng);
  EXPECT_NE(testing::ErrorOf([&] { EvaluateCameraAccuracy(truth, truth); }).find("at least 3"), std::string::npos);
}

TEST(GroundTruthCameras, StrechaFileRoundTrip) {
  testing::ScopedTempDir dir;
  std::mt19937 rng(2);
  GroundTruthCamera c;
  c.K << 2759.48, 0, 1520.69, 0, 2764.16, 1006.81, 0, 0, 1;
  c.R_world_to_camera = RandomRotation(rng);
  c.center = Eigen::Vector3d(-7.28, -7.57, 0.20);
  c.width = 3072;
  c.height = 2048;
  WriteStrechaCamera(c, dir.path() + "/0000.jpg.camera");
  auto all = ReadStrechaCameras(dir.path());
  ASSERT_EQ(all.count("0000.jpg"), 1u);
  const GroundTruthCamera& r = all.at("0000.jpg");
  EXPECT_LT((r.K - c.K).norm(), 1e-9);
  EXPECT_LT((r.R_world_to_camera - c.R_world_to_camera).norm(), 1e-9);
  EXPECT_LT((r.center - c.center).norm(), 1e-12);
  EXPECT_EQ(r.width, 3072);
  EXPECT_EQ(r.height, 2048);
}

TEST(GroundTruthCameras, RejectsDamagedFiles) {
  testing::ScopedTempDir dir;
  const std::string path = dir.path() + "/a.camera";
  WriteStrechaCamera(GroundTruthCamera{1000 * Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(),
                                       Eigen::Vector3d::Zero(), 64, 48},
                     path);
  std::string text;
  {
    std::ifstream in(path);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& s) { std::ofstream(path) << s; };
  write(text.substr(0, text.size() / 2));
  EXPECT_NE(testing::ErrorOf([&] { ReadStrechaCamera(path); }).find("expected 26 numbers"), std::string::npos);
  std::string bad_rotation = text;
  bad_rotation.replace(bad_rotation.find("\n1 0 0\n"), 7, "\n2 0 0\n");
  write(bad_rotation);
  EXPECT_NE(testing::ErrorOf([&] { ReadStrechaCamera(path); }).find("not a rotation"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { ReadStrechaCameras(dir.path() + "/missing"); }).find("no such"), std::string::npos);
  testing::ScopedTempDir empty;
  EXPECT_NE(testing::ErrorOf([&] { ReadStrechaCameras(empty.path()); }).find("no .camera"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
