#include "training/frame_network_trainer.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <random>

#include "dataset/scene_dataset.h"
#include "features/patch_sampler.h"
#include "frames/frame_estimator.h"
#include "network/frame_network.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "support/tiny_scene.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {

Eigen::Matrix2d TurnedRotation(double a) {
  Eigen::Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r;
}

// A prepared scene of `points` points seen in `views` views, each view of a
// point its texture turned by a random angle: the planes J are those rotations
// and the keypoint frames the identity, so RelativePatchAffine is the rotation
// between two views. Each texture has one bright blob off centre (something a
// network can point at) and weaker ones around it. With max_stretch > 1 each
// view also stretches its texture along a random axis, by up to that factor
// (J = R(beta) diag(s, 1 / s) R(gamma)), and the textures are round blobs
// about the centre, so that the skew shows in the picture.
void WriteTurnedScene(const std::string& dir, int points, int views, uint64_t seed, double max_stretch = 1) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0, 1);
  constexpr int kSize = 64;
  SceneDataset scene;
  scene.name = std::filesystem::path(dir).filename().string();
  for (int v = 0; v < views; ++v) scene.images.push_back("view" + std::to_string(v) + ".png");
  scene.window_k = kReferenceWindowK;
  scene.crop_size = kSize;
  scene.crop_span = std::sqrt(2.0);
  scene.crop_blur = 0.25;
  std::vector<uint8_t> crops;
  for (int p = 0; p < points; ++p) {
    struct Blob { double x, y, sigma, amplitude; };
    std::vector<Blob> blobs;
    const double a = 2 * M_PI * uniform(rng);
    if (max_stretch > 1) {
      blobs.push_back({0, 0, 4, 120});  // round in the plane: its ellipse in the view is the skew
    } else {
      blobs.push_back({6 * std::cos(a), 6 * std::sin(a), 3, 110});
      for (int k = 0; k < 3; ++k) {
        const double b = 2 * M_PI * uniform(rng), r = 9 * uniform(rng);
        blobs.push_back({r * std::cos(b), r * std::sin(b), 2 + 3 * uniform(rng), 80 * uniform(rng) - 40});
      }
    }
    for (int v = 0; v < views; ++v) {
      const double beta = 2 * M_PI * uniform(rng);
      PatchGeometry g{};
      Eigen::Matrix2d j = TurnedRotation(beta);
      if (max_stretch > 1) {
        const double stretch = std::exp(std::log(max_stretch) * uniform(rng));
        j = j * Eigen::Vector2d(stretch, 1 / stretch).asDiagonal() * TurnedRotation(2 * M_PI * uniform(rng));
      }
      g.plane[0] = static_cast<float>(j(0, 0)), g.plane[1] = static_cast<float>(j(0, 1));
      g.plane[2] = static_cast<float>(j(1, 0)), g.plane[3] = static_cast<float>(j(1, 1));
      g.frame[0] = g.frame[3] = 1;
      scene.geometry.push_back(g);
      scene.records.push_back({static_cast<uint32_t>(v), static_cast<uint32_t>(p), 0, 0, 1, 0});
      // Crop pixel offset d shows the texture at J^-1 d.
      const Eigen::Matrix2d inverse = j.inverse();
      for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
          const Eigen::Vector2d q = inverse * Eigen::Vector2d(x - kSize / 2, y - kSize / 2);
          double value = 90;
          for (const Blob& b : blobs)
            value += b.amplitude * std::exp(-((q.x() - b.x) * (q.x() - b.x) + (q.y() - b.y) * (q.y() - b.y)) /
                                            (2 * b.sigma * b.sigma));
          crops.push_back(static_cast<uint8_t>(std::clamp(value + 4 * (uniform(rng) - 0.5), 0.0, 255.0)));
        }
    }
  }
  for (int va = 0; va < views; ++va)
    for (int vb = va + 1; vb < views; ++vb) {
      ImagePairSet set{static_cast<uint32_t>(va), static_cast<uint32_t>(vb), 0.5f, false, {}};
      for (int p = 0; p < points; ++p)
        set.correspondences.push_back({static_cast<uint32_t>(p * views + va), static_cast<uint32_t>(p * views + vb), 0.5f});
      scene.pairs.push_back(set);
    }
  WriteSceneDataset(dir, scene, std::vector<uint8_t>(scene.records.size() * 32 * 32, 0), crops);
}

torch::Tensor OriUnit(double theta) { return torch::tensor({std::sin(theta) * 0.4, std::cos(theta) * 0.4}).view({1, 2}); }

TEST(OrientationLoss, ZeroAtTheExactAnglesAndGrowsWithTheError) {
  const double theta_a = 0.8, phi = 2.5;
  const torch::Tensor p = torch::tensor({phi}), w = torch::ones({1});
  double previous = -1;
  for (double error : {0.0, 0.1, 0.5, 1.5, 3.0}) {
    const double loss =
        OrientationLoss(OriUnit(theta_a).to(torch::kFloat32), OriUnit(theta_a - phi + error).to(torch::kFloat32),
                        p.to(torch::kFloat32), w).item<double>();
    if (error == 0) EXPECT_NEAR(loss, 0, 1e-6);
    EXPECT_NEAR(loss, 1 - std::cos(error), 1e-5);
    EXPECT_GT(loss, previous);
    previous = loss;
    EXPECT_NEAR(OrientationErrorsDegrees(OriUnit(theta_a).to(torch::kFloat32),
                                         OriUnit(theta_a - phi + error).to(torch::kFloat32), p.to(torch::kFloat32))[0],
                error * 180 / M_PI, 1e-3);
  }
}

TEST(OrientationLoss, TargetIsThePolarRotationAndUndoesItInTheFrameStage) {
  Eigen::Matrix2d shear;
  shear << 1.6, 0.3, 0.3, 0.8;  // symmetric positive: no rotation of its own
  const Eigen::Matrix2d t = TurnedRotation(0.7) * shear;
  EXPECT_NEAR(RelativeRotationAngle(t), 0.7, 1e-9);
  EXPECT_NEAR(Anisotropy(TurnedRotation(1.0) * 3.0), 1.0, 1e-9);
  EXPECT_GT(Anisotropy(t), 1.5);
  // theta_b = theta_a - phi makes R(theta_b)^-1 T R(theta_a) rotation-free, as OriNetRotation applies R.
  const double theta_a = -1.1, theta_b = theta_a - RelativeRotationAngle(t);
  auto frame_rotation = [](double a) {
    const PatchFrame r = OriNetRotation(a);
    Eigen::Matrix2d m;
    m << r.a, r.b, r.c, r.d;
    return m;
  };
  const Eigen::Matrix2d rest = frame_rotation(theta_b).inverse() * t * frame_rotation(theta_a);
  EXPECT_NEAR(rest(0, 1), rest(1, 0), 1e-6);  // symmetric: its polar rotation is the identity
  EXPECT_NEAR(RelativeRotationAngle(rest), 0, 1e-6);
}

// Cut at theta_a and theta_a - phi, two views of one point show the same picture.
TEST(OrientationLoss, InputsCutAtTheTargetAnglesAgree) {
  testing::ScopedTempDir dir;
  WriteTurnedScene(dir / "s", 1, 2, 3);
  const SceneDataset scene = ReadSceneDataset(dir / "s");
  const auto crops = OpenWideCrops(scene);
  const double phi = RelativeRotationAngle(RelativePatchAffine(scene, 0, 1));
  std::vector<float> a(1024), b(1024), wrong(1024);
  const double theta = 0.4;
  FrameInputFromCrop(crops->patch(0), 64, scene.crop_span, scene.window_k, kFrameRegion, theta, a.data());
  FrameInputFromCrop(crops->patch(1), 64, scene.crop_span, scene.window_k, kFrameRegion, theta - phi, b.data());
  FrameInputFromCrop(crops->patch(1), 64, scene.crop_span, scene.window_k, kFrameRegion, theta + phi, wrong.data());
  double same = 0, other = 0;
  for (int i = 0; i < 1024; ++i) same += std::abs(a[i] - b[i]), other += std::abs(a[i] - wrong[i]);
  EXPECT_LT(same / 1024, 3.0);
  EXPECT_GT(other, 3 * same);
}

// The written file is what FrameNetwork loads, and gives the module's eval-mode outputs.
TEST(OrientationNetwork, SavedFileLoadsAsOriNetWithTheSameOutputs) {
  torch::manual_seed(5);
  TrainableFrameNet net;
  const torch::Tensor x = torch::rand({12, 1, 32, 32}) * 255;
  net->train();
  for (int i = 0; i < 5; ++i) net->forward(x);  // BatchNorm statistics off their initial 0 / 1
  net->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor expected = net->forward(x).contiguous();
  const StateDict dict = FrameNetStateDict(net);
  EXPECT_TRUE(dict.count("features.0.weight") && dict.count("features.1.running_var") &&
              dict.count("features.19.weight") && dict.count("features.19.bias"));
  EXPECT_EQ(dict.size(), 7u + 12u + 1u);  // 7 weights, 6 x 2 statistics, the head's bias
  testing::ScopedTempDir dir;
  WriteFrameNet(dir / "orinet.pth", net);
  NetworkOptions options;
  options.precision = Precision::kFp32;
  const FrameNetwork loaded = LoadFrameNetwork(FrameNetworkKind::kOriNet, dir / "orinet.pth", options);
  std::vector<float> out(12 * 2);
  loaded.Run(x.contiguous().data_ptr<float>(), 12, out.data());
  for (int i = 0; i < 12; ++i) {
    EXPECT_NEAR(out[2 * i], expected[i][0].item<float>(), 1e-4);
    EXPECT_NEAR(out[2 * i + 1], expected[i][1].item<float>(), 1e-4);
  }
  // And reads back into the module.
  TrainableFrameNet again;
  const std::vector<uint8_t> bytes = ReadFileBytes(dir / "orinet.pth");
  LoadFrameNet(ParseLegacyTorchStateDict(bytes.data(), bytes.size(), "orinet.pth"), again, "orinet.pth");
  again->eval();
  EXPECT_TRUE(torch::allclose(again->forward(x), expected, 1e-5, 1e-5));
}

Eigen::Matrix2d Rows(const torch::Tensor& m, int i) {
  Eigen::Matrix2d r;
  r << m[i][0].item<double>(), m[i][1].item<double>(), m[i][2].item<double>(), m[i][3].item<double>();
  return r;
}

// The differentiable shape is AffNetShape's, and the loss is zero exactly when
// the two shapes undo T's skew (M a similarity), growing with what is left.
TEST(ShapeLoss, ZeroWhenTheShapesUndoTheSkewAndGrowsWithTheAxisRatio) {
  const torch::Tensor xa = torch::tensor({{0.3f, -0.2f, -0.15f}}), xb = torch::tensor({{-0.25f, 0.4f, 0.1f}});
  const torch::Tensor a = AffNetShapeTensor(xa), b = AffNetShapeTensor(xb);
  for (const auto& [x, shape] : {std::pair{xa, a}, std::pair{xb, b}}) {
    std::vector<float> raw(x.data_ptr<float>(), x.data_ptr<float>() + 3);
    const PatchFrame f = AffNetShape(raw.data());
    EXPECT_NEAR(shape[0][0].item<float>(), f.a, 1e-6);
    EXPECT_NEAR(shape[0][1].item<float>(), f.b, 1e-6);
    EXPECT_NEAR(shape[0][2].item<float>(), f.c, 1e-6);
    EXPECT_NEAR(shape[0][3].item<float>(), f.d, 1e-6);
    EXPECT_NEAR(f.a * f.d - f.b * f.c, 1, 1e-5);
  }
  const Eigen::Matrix2d ea = Rows(a, 0), eb = Rows(b, 0);
  const torch::Tensor w = torch::ones({1});
  double previous = -1;
  for (double stretch : {1.0, 1.2, 1.5, 2.5}) {
    // T = A_b S A_a^-1 with S a similarity times diag(stretch, 1 / stretch).
    const Eigen::Matrix2d similarity = 1.7 * TurnedRotation(0.9);
    const Eigen::Matrix2d t =
        eb * similarity * Eigen::Vector2d(stretch, 1 / stretch).asDiagonal() * ea.inverse();
    const torch::Tensor tt = torch::tensor({{t(0, 0), t(0, 1), t(1, 0), t(1, 1)}}).to(torch::kFloat32);
    const Eigen::Matrix2d m = Rows(ShapeResidual(xa, xb, tt), 0);
    EXPECT_LT((m - eb.inverse() * t * ea).norm(), 1e-5);
    const double loss = ShapeLoss(xa, xb, tt, w).item<double>();
    EXPECT_NEAR(loss, std::pow(std::log(stretch * stretch), 2), stretch == 1 ? 1e-5 : 1e-4);
    EXPECT_NEAR(ShapeAxisRatios(xa, xb, tt)[0], stretch * stretch, 1e-3);
    EXPECT_GT(loss, previous);
    previous = loss;
  }
}

// The written AffNet file is what FrameNetwork loads, with the module's eval-mode outputs.
TEST(ShapeNetwork, SavedFileLoadsAsAffNetWithTheSameOutputs) {
  torch::manual_seed(6);
  TrainableFrameNet net(FrameNetworkKind::kAffNet);
  const torch::Tensor x = torch::rand({10, 1, 32, 32}) * 255;
  net->train();
  for (int i = 0; i < 5; ++i) net->forward(x);
  net->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor expected = net->forward(x).contiguous();
  ASSERT_EQ(expected.size(1), 3);
  testing::ScopedTempDir dir;
  WriteFrameNet(dir / "affnet.pth", net);
  NetworkOptions options;
  options.precision = Precision::kFp32;
  const FrameNetwork loaded = LoadFrameNetwork(FrameNetworkKind::kAffNet, dir / "affnet.pth", options);
  std::vector<float> out(10 * 3);
  loaded.Run(x.contiguous().data_ptr<float>(), 10, out.data());
  for (int i = 0; i < 10; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(out[3 * i + k], expected[i][k].item<float>(), 1e-4);
  // An OriNet file is not an AffNet: one line naming the file.
  TrainableFrameNet ori;
  WriteFrameNet(dir / "orinet.pth", ori);
  const std::vector<uint8_t> bytes = ReadFileBytes(dir / "orinet.pth");
  TrainableFrameNet shape(FrameNetworkKind::kAffNet);
  const std::string e = testing::ErrorOf(
      [&] { LoadFrameNet(ParseLegacyTorchStateDict(bytes.data(), bytes.size(), "orinet.pth"), shape, "orinet.pth"); });
  EXPECT_NE(e.find("orinet.pth: 'features.19.weight' has the wrong shape for AffNet"), std::string::npos) << e;
}

FrameTrainOptions SmallOriRun(const testing::ScopedTempDir& dir) {
  FrameTrainOptions o;
  o.scenes = {dir / "train"};
  o.validation = {dir / "val"};
  o.out_dir = dir / "run";
  o.batch_pairs = 16;
  o.lr = 3e-3;
  o.validate_every = 1000;
  o.checkpoint_every = 1000;
  o.threads = 1;
  return o;
}

TEST(OrientationTraining, ReducesTheHeldOutAngleError) {
  testing::ScopedTempDir dir;
  WriteTurnedScene(dir / "train", 40, 3, 11);
  WriteTurnedScene(dir / "val", 16, 3, 12);
  FrameTrainOptions o = SmallOriRun(dir);
  o.steps = 300;
  const FrameTrainResult r = TrainFrameNetwork(o);
  EXPECT_EQ(r.train_pairs, 120u);
  EXPECT_EQ(r.validation_pairs, 48u);
  EXPECT_GT(r.initial_validation, 30);
  EXPECT_LT(r.validation, 0.5 * r.initial_validation);
  EXPECT_LE(r.best_validation, r.validation);
  // The file the frame stage would load.
  EXPECT_NO_THROW(LoadFrameNetwork(FrameNetworkKind::kOriNet, r.weights_path, NetworkOptions{}));
  EXPECT_TRUE(std::filesystem::exists(dir / "run/best.pth"));
  // And the frame stage takes it as it stands.
  FrameOptions frames;
  frames.method = FrameMethod::kOriNet;
  frames.orinet_path = r.weights_path;
  const FrameEstimator estimator(frames, NetworkOptions{});
  cv::Mat image(96, 96, CV_8U);
  cv::randu(image, 0, 255);
  Keypoints kps(2);
  kps[0].x = kps[0].y = 40, kps[0].scale = 2;
  kps[1].x = 50, kps[1].y = 60, kps[1].scale = 3;
  estimator.Estimate(image, &kps);
  for (const Keypoint& kp : kps) EXPECT_TRUE(std::isfinite(kp.orientation));
}

TEST(ShapeTraining, ReducesTheHeldOutResidualAxisRatio) {
  testing::ScopedTempDir dir;
  WriteTurnedScene(dir / "train", 40, 3, 41, 1.6);
  WriteTurnedScene(dir / "val", 16, 3, 42, 1.6);
  FrameTrainOptions o = SmallOriRun(dir);
  o.kind = FrameNetworkKind::kAffNet;
  o.steps = 300;
  o.lr = 3e-4;  // measured: at 3e-3 the unbounded loss throws the shapes off (held-out 1.9 -> 2.5)
  const FrameTrainResult r = TrainFrameNetwork(o);
  EXPECT_GT(r.train_pairs, 100u);  // of 120: those within the shape default of 4 (measured 113)
  EXPECT_LT(r.train_pairs, 120u);
  std::printf("[ shape    ] held-out median axis ratio: circles %.3f, untrained %.3f, trained %.3f\n",
              r.untrained_reference, r.initial_validation, r.validation);
  EXPECT_GT(r.untrained_reference, 1.3);
  // Measured: circles 1.91, trained 1.17.
  EXPECT_LT(r.validation - 1, 0.5 * (r.untrained_reference - 1));
  EXPECT_TRUE(std::filesystem::exists(dir / "run/affnet.pth"));
  FrameOptions frames;
  frames.method = FrameMethod::kAffNet;
  frames.affnet_path = r.weights_path;
  const FrameEstimator estimator(frames, NetworkOptions{});
  cv::Mat image(96, 96, CV_8U);
  cv::randu(image, 0, 255);
  Keypoints kps(1);
  kps[0].x = kps[0].y = 48, kps[0].scale = 2;
  estimator.Estimate(image, &kps);
  EXPECT_TRUE(std::isfinite(kps[0].orientation));
}

// Pairs on a curved patch's plane, strongly skewed or mirrored are not trained on.
TEST(OrientationTraining, DropsPairsOnCurvedSkewedOrMirroredPlanes) {
  testing::ScopedTempDir dir;
  WriteTurnedScene(dir / "plain", 5, 2, 31);
  WriteTurnedScene(dir / "val", 4, 2, 32);
  SceneDataset scene = ReadSceneDataset(dir / "plain");
  const auto patches = scene.patches;
  const auto crops = OpenWideCrops(scene);
  scene.geometry[0].surface_variation = 0.2f;  // point 0: a crease
  scene.geometry[3].plane[0] *= 3, scene.geometry[3].plane[2] *= 3;  // point 1, view 1: stretched 3x
  scene.geometry[5].plane[1] *= -1, scene.geometry[5].plane[3] *= -1;  // point 2, view 1: mirrored
  std::vector<uint8_t> pixels(patches->patch(0), patches->patch(0) + patches->size() * 1024);
  std::vector<uint8_t> crop_pixels(crops->patch(0), crops->patch(0) + crops->size() * 64 * 64);
  WriteSceneDataset(dir / "train", scene, pixels, crop_pixels);
  FrameTrainOptions o = SmallOriRun(dir);
  o.steps = 1;
  EXPECT_EQ(TrainFrameNetwork(o).train_pairs, 2u);
  o.out_dir = dir / "shape";  // the shape network's default takes skews up to 4
  o.kind = FrameNetworkKind::kAffNet;
  EXPECT_EQ(TrainFrameNetwork(o).train_pairs, 3u);
  o.kind = FrameNetworkKind::kOriNet;
  o.out_dir = dir / "loose";
  o.max_surface_variation = 0.5;
  o.max_anisotropy = 4;
  EXPECT_EQ(TrainFrameNetwork(o).train_pairs, 4u);  // the mirrored pair never
}

TEST(OrientationTraining, ResumeContinuesWhereTheCheckpointStopped) {
  testing::ScopedTempDir dir;
  WriteTurnedScene(dir / "train", 8, 3, 21);
  WriteTurnedScene(dir / "val", 4, 3, 22);
  FrameTrainOptions straight = SmallOriRun(dir);
  straight.out_dir = dir / "straight";
  straight.steps = 12;
  TrainFrameNetwork(straight);

  FrameTrainOptions o = SmallOriRun(dir);
  o.steps = 6;
  TrainFrameNetwork(o);
  o.steps = 12;
  EXPECT_NE(testing::ErrorOf([&] { TrainFrameNetwork(o); }).find("--resume"), std::string::npos);
  o.resume = true;
  FrameTrainOptions changed = o;
  changed.lr = 1e-2;
  EXPECT_NE(testing::ErrorOf([&] { TrainFrameNetwork(changed); }).find("different configuration"),
            std::string::npos);
  const FrameTrainResult r = TrainFrameNetwork(o);
  EXPECT_EQ(r.start_step, 6);
  auto read = [](const std::string& path) {
    const std::vector<uint8_t> bytes = ReadFileBytes(path);
    return ParseLegacyTorchStateDict(bytes.data(), bytes.size(), path);
  };
  const StateDict a = read(dir / "straight/orinet.pth"), b = read(dir / "run/orinet.pth");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [key, t] : a)
    for (size_t i = 0; i < t.values.size(); ++i) ASSERT_NEAR(t.values[i], b.at(key).values[i], 1e-4) << key;
}

TEST(OrientationTraining, RefusesScenesWithoutPatchGeometryInOneLine) {
  testing::ScopedTempDir dir;
  testing::WriteTinyScene(dir / "train", "train", 4, 2, 1);
  WriteTurnedScene(dir / "val", 4, 2, 2);
  FrameTrainOptions o = SmallOriRun(dir);
  o.steps = 1;
  const std::string e = testing::ErrorOf([&] { TrainFrameNetwork(o); });
  EXPECT_NE(e.find("index.bin"), std::string::npos) << e;
  EXPECT_NE(e.find("version 1"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  o.validation = o.scenes;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("both a training and a validation"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
