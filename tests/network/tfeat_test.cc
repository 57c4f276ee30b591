// TFeat: the authors' state dict read through torch::pickle_load, and the
// forward pass against a plain-loop reference of tfeat_model.py on weights
// written by LibTorch's own pickler (so the test needs no ../shared).
#include "network/tfeat.h"

#include <gtest/gtest.h>
#include <torch/serialize.h>
#include <torch/torch.h>

#include <cmath>
#include <fstream>
#include <random>

#include "describe/feature_extractor.h"
#include "network/torch_state_dict.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "support/test_images.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {

using testing::ErrorOf;
using testing::ScopedTempDir;

std::map<std::string, torch::Tensor> RandomTfeatWeights(int seed) {
  torch::manual_seed(seed);
  return {{"features.1.weight", torch::randn({32, 1, 7, 7}) * 0.2},   {"features.1.bias", torch::randn({32}) * 0.1},
          {"features.4.weight", torch::randn({64, 32, 6, 6}) * 0.05}, {"features.4.bias", torch::randn({64}) * 0.1},
          {"descr.0.weight", torch::randn({128, 4096}) * 0.02},       {"descr.0.bias", torch::randn({128}) * 0.1}};
}

void WriteStateDict(const std::string& path, const std::map<std::string, torch::Tensor>& tensors) {
  c10::Dict<std::string, at::Tensor> dict;
  for (const auto& [name, t] : tensors) dict.insert(name, t);
  const std::vector<char> bytes = torch::pickle_save(torch::IValue(dict));
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// tfeat_model.py in plain loops: InstanceNorm2d (biased variance, eps 1e-5),
// conv 7x7, tanh, max-pool 2, conv 6x6, tanh, linear, tanh.
std::vector<float> ReferenceTfeat(const std::map<std::string, torch::Tensor>& w, const float* patch) {
  auto at = [&](const std::string& name) { return w.at(name).contiguous(); };
  const torch::Tensor w1 = at("features.1.weight"), b1 = at("features.1.bias"), w2 = at("features.4.weight"),
                      b2 = at("features.4.bias"), w3 = at("descr.0.weight"), b3 = at("descr.0.bias");
  const float *W1 = w1.data_ptr<float>(), *B1 = b1.data_ptr<float>(), *W2 = w2.data_ptr<float>(),
              *B2 = b2.data_ptr<float>(), *W3 = w3.data_ptr<float>(), *B3 = b3.data_ptr<float>();
  double mean = 0, var = 0;
  for (int i = 0; i < 1024; ++i) mean += patch[i];
  mean /= 1024;
  for (int i = 0; i < 1024; ++i) var += (patch[i] - mean) * (patch[i] - mean);
  var /= 1024;
  std::vector<double> x(1024);
  for (int i = 0; i < 1024; ++i) x[i] = (patch[i] - mean) / std::sqrt(var + 1e-5);
  std::vector<double> c1(32 * 26 * 26), p1(32 * 13 * 13), c2(64 * 8 * 8);
  for (int o = 0; o < 32; ++o)
    for (int r = 0; r < 26; ++r)
      for (int c = 0; c < 26; ++c) {
        double s = B1[o];
        for (int i = 0; i < 7; ++i)
          for (int j = 0; j < 7; ++j) s += W1[(o * 7 + i) * 7 + j] * x[(r + i) * 32 + c + j];
        c1[(o * 26 + r) * 26 + c] = std::tanh(s);
      }
  for (int o = 0; o < 32; ++o)
    for (int r = 0; r < 13; ++r)
      for (int c = 0; c < 13; ++c) {
        double m = -2;
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) m = std::max(m, c1[(o * 26 + 2 * r + i) * 26 + 2 * c + j]);
        p1[(o * 13 + r) * 13 + c] = m;
      }
  for (int o = 0; o < 64; ++o)
    for (int r = 0; r < 8; ++r)
      for (int c = 0; c < 8; ++c) {
        double s = B2[o];
        for (int ci = 0; ci < 32; ++ci)
          for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) s += W2[((o * 32 + ci) * 6 + i) * 6 + j] * p1[(ci * 13 + r + i) * 13 + c + j];
        c2[(o * 8 + r) * 8 + c] = std::tanh(s);
      }
  std::vector<float> out(128);
  for (int o = 0; o < 128; ++o) {
    double s = B3[o];
    for (int i = 0; i < 4096; ++i) s += W3[o * 4096 + i] * c2[i];
    out[o] = static_cast<float>(std::tanh(s));
  }
  return out;
}

std::vector<float> RandomPatches(int count, int seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 255.0f);
  std::vector<float> p(static_cast<size_t>(count) * 1024);
  for (float& v : p) v = u(rng);
  return p;
}

TEST(Tfeat, ForwardEqualsThePlainLoopReference) {
  ScopedTempDir dir;
  const auto weights = RandomTfeatWeights(3);
  WriteStateDict(dir / "tfeat.params", weights);
  const std::vector<float> patches = RandomPatches(3, 5);
  TfeatNetwork raw(dir / "tfeat.params", {}, /*normalize=*/false), unit(dir / "tfeat.params");
  std::vector<float> r(3 * 128), u(3 * 128);
  raw.Describe(patches.data(), 3, r.data());
  unit.Describe(patches.data(), 3, u.data());
  for (int k = 0; k < 3; ++k) {
    const std::vector<float> expected = ReferenceTfeat(weights, patches.data() + k * 1024);
    double norm = 0;
    for (int i = 0; i < 128; ++i) {
      EXPECT_NEAR(r[k * 128 + i], expected[i], 1e-4) << "patch " << k << " dim " << i;
      norm += static_cast<double>(r[k * 128 + i]) * r[k * 128 + i];
    }
    for (int i = 0; i < 128; ++i) EXPECT_NEAR(u[k * 128 + i], r[k * 128 + i] / std::sqrt(norm), 1e-6);
  }
  EXPECT_EQ(raw.id().rfind("tfeat-", 0), 0u);
  EXPECT_EQ(raw.id().size(), 16u);
}

// torch.save's two formats give the same network: the zip one (PyTorch >= 1.6,
// read by torch::pickle_load) and the legacy one (the published weights).
TEST(Tfeat, LegacyAndZipWeightFilesAgree) {
  ScopedTempDir dir;
  const auto weights = RandomTfeatWeights(8);
  WriteStateDict(dir / "zip.params", weights);
  StateDict legacy;
  for (const auto& [name, t] : weights) {
    const torch::Tensor c = t.contiguous();
    legacy[name] = {c.sizes().vec(), std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel())};
  }
  const std::vector<uint8_t> bytes = LegacyTorchStateDictBytes(legacy);
  WriteFileAtomic(dir / "legacy.params", bytes.data(), bytes.size());
  const std::vector<float> patches = RandomPatches(2, 9);
  std::vector<float> a(256), b(256);
  TfeatNetwork(dir / "zip.params").Describe(patches.data(), 2, a.data());
  TfeatNetwork(dir / "legacy.params").Describe(patches.data(), 2, b.data());
  EXPECT_EQ(a, b);
}

TEST(Tfeat, InstanceNormMakesItBlindToGainAndOffset) {
  ScopedTempDir dir;
  WriteStateDict(dir / "tfeat.params", RandomTfeatWeights(4));
  std::vector<float> patches = RandomPatches(2, 6);
  for (int i = 0; i < 1024; ++i) patches[1024 + i] = 0.5f * patches[i] + 40.0f;
  TfeatNetwork net(dir / "tfeat.params");
  std::vector<float> d(2 * 128);
  net.Describe(patches.data(), 2, d.data());
  for (int i = 0; i < 128; ++i) EXPECT_NEAR(d[i], d[128 + i], 1e-4);
}

TEST(Tfeat, BadWeightFilesAreOneLineErrors) {
  ScopedTempDir dir;
  const std::string missing = ErrorOf([&] { TfeatNetwork(dir / "none.params"); });
  EXPECT_NE(missing.find("TFeat weights not found at " + (dir / "none.params")), std::string::npos) << missing;
  std::ofstream(dir / "junk.params") << "not a pickle";
  const std::string junk = ErrorOf([&] { TfeatNetwork(dir / "junk.params"); });
  EXPECT_NE(junk.find("not a readable PyTorch state dict"), std::string::npos) << junk;
  auto weights = RandomTfeatWeights(1);
  weights["features.4.weight"] = torch::zeros({64, 32, 5, 5});
  WriteStateDict(dir / "shape.params", weights);
  const std::string shape = ErrorOf([&] { TfeatNetwork(dir / "shape.params"); });
  EXPECT_NE(shape.find("'features.4.weight' has the wrong shape"), std::string::npos) << shape;
  weights.erase("descr.0.bias");
  weights["features.4.weight"] = torch::zeros({64, 32, 6, 6});
  WriteStateDict(dir / "short.params", weights);
  const std::string short_dict = ErrorOf([&] { TfeatNetwork(dir / "short.params"); });
  EXPECT_NE(short_dict.find("no tensor 'descr.0.bias'"), std::string::npos) << short_dict;
  for (const std::string& m : {missing, junk, shape, short_dict}) EXPECT_EQ(m.find('\n'), std::string::npos) << m;
}

TEST(Tfeat, ExtractorDescribesKeypointsWithIt) {
  ScopedTempDir dir;
  WriteStateDict(dir / "tfeat.params", RandomTfeatWeights(7));
  ExtractionOptions o;
  o.kind = DescriptorKind::kTfeat;
  o.model_path = dir / "tfeat.params";
  o.detector.max_keypoints = 300;
  FeatureExtractor extractor(o);
  const cv::Mat image = testing::TexturedImage(320, 240, 9);
  FeatureSet f = extractor.Extract(image);
  ASSERT_GT(f.keypoints.size(), 50u);
  EXPECT_EQ(f.kind, DescriptorKind::kTfeat);
  EXPECT_EQ(f.model_id, TfeatNetwork(o.model_path).id());
  EXPECT_DOUBLE_EQ(extractor.window_k(), kTfeatWindowK);
  for (int i = 0; i < f.descriptors.rows; ++i) EXPECT_NEAR(cv::norm(f.descriptors.row(i)), 1.0, 1e-5);
  // The same keypoints described again give the same descriptors.
  FeatureSet g = extractor.Describe(image, f.keypoints);
  EXPECT_EQ(cv::norm(f.descriptors, g.descriptors, cv::NORM_INF), 0.0);
}

// The published weights, where ../shared/models has them.
TEST(Tfeat, PublishedLibertyWeightsLoad) {
  const std::string path = DefaultTfeatWeightsPath();
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << path << " is missing (published weights live in ../shared/models)";
  TfeatNetwork net(path, {}, false);
  const std::vector<float> patches = RandomPatches(4, 8);
  std::vector<float> d(4 * 128);
  net.Describe(patches.data(), 4, d.data());
  for (float v : d) {
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_LE(std::abs(v), 1.0f);  // tanh outputs (saturated ones round to 1)
  }
}

}  // namespace
}  // namespace geodesc
