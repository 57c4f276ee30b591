// The frame networks' backends (optimised TorchScript graph, oneDNN bf16,
// functional) on the same patches, with random weights of the published
// shapes; tests/python/test_frame_networks.py holds the published weights
// against an independent PyTorch implementation.
#include "network/frame_network.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/cpu_skip.h"
#include "support/error_of.h"

namespace geodesc {
namespace {

StateDict RandomFrameWeights(FrameNetworkKind kind, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> w(0.0f, 1.0f);
  std::uniform_real_distribution<float> mean(-0.3f, 0.3f), var(0.2f, 3.0f);
  StateDict d;
  const int in[6] = {1, 16, 16, 32, 32, 64}, out[6] = {16, 16, 32, 32, 64, 64}, at[6] = {0, 3, 6, 9, 12, 15};
  auto fill = [&](const std::string& key, std::vector<int64_t> shape, auto&& value) {
    StateDictTensor& t = d[key];
    t.shape = shape;
    int64_t n = 1;
    for (int64_t s : shape) n *= s;
    for (int64_t i = 0; i < n; ++i) t.values.push_back(value());
  };
  for (int i = 0; i < 6; ++i) {
    const float scale = std::sqrt(2.0f / (9.0f * in[i]));
    fill("features." + std::to_string(at[i]) + ".weight", {out[i], in[i], 3, 3}, [&] { return scale * w(rng); });
    fill("features." + std::to_string(at[i] + 1) + ".running_mean", {out[i]}, [&] { return mean(rng); });
    fill("features." + std::to_string(at[i] + 1) + ".running_var", {out[i]}, [&] { return var(rng); });
  }
  const int k = kind == FrameNetworkKind::kAffNet ? 3 : 2;
  fill("features.19.weight", {k, 64, 8, 8}, [&] { return 0.02f * w(rng); });
  fill("features.19.bias", {k}, [&] { return 0.1f * w(rng); });
  return d;
}

std::vector<float> Patches(size_t count) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 255.0f);
  std::vector<float> p(count * 1024);
  for (float& v : p) v = u(rng);
  return p;
}

std::vector<float> RunFrameNetwork(FrameNetworkKind kind, bool optimize, Precision precision, std::string* backend = nullptr) {
  NetworkOptions o;
  o.batch_size = 8;  // 21 patches: the last batch partial
  o.device = Device::kCpu;
  o.optimize = optimize;
  o.precision = precision;
  const FrameNetwork net(kind, RandomFrameWeights(kind, 5), o, "random");
  if (backend) *backend = net.backend_name();
  const std::vector<float> patches = Patches(21);
  std::vector<float> out(21 * static_cast<size_t>(net.outputs()));
  net.Run(patches.data(), 21, out.data());
  return out;
}

double MaxDiff(const std::vector<float>& a, const std::vector<float>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(static_cast<double>(a[i]) - b[i]));
  return m;
}

TEST(FrameNetwork, Fp32BackendsAgree) {
  for (FrameNetworkKind kind : {FrameNetworkKind::kAffNet, FrameNetworkKind::kOriNet}) {
    std::string backend;
    const std::vector<float> optimised = RunFrameNetwork(kind, true, Precision::kFp32, &backend);
    EXPECT_NE(backend.find("optimised"), std::string::npos) << backend;
    const std::vector<float> functional = RunFrameNetwork(kind, false, Precision::kFp32);
    EXPECT_LT(MaxDiff(optimised, functional), 1e-5) << FrameNetworkName(kind);
    double largest = 0;
    for (float v : functional) largest = std::max(largest, std::abs(static_cast<double>(v)));
    EXPECT_GT(largest, 1e-3) << "outputs trivially zero";
  }
}

TEST(FrameNetwork, Bf16IsCloseToFp32) {
  GEODESC_SKIP_WITHOUT_BF16();
  for (FrameNetworkKind kind : {FrameNetworkKind::kAffNet, FrameNetworkKind::kOriNet}) {
    const std::vector<float> fp32 = RunFrameNetwork(kind, false, Precision::kFp32);
    for (bool optimize : {true, false}) {
      const double d = MaxDiff(RunFrameNetwork(kind, optimize, Precision::kBf16), fp32);
      EXPECT_LT(d, 0.03) << FrameNetworkName(kind) << " optimize " << optimize;
      EXPECT_GT(d, 0.0) << "really computed in bf16";
    }
  }
}

TEST(FrameNetwork, Bf16RefusedWhereTheCpuCannotRunIt) {
  GEODESC_SKIP_WITH_BF16();
  const std::string e = testing::ErrorOf([] { RunFrameNetwork(FrameNetworkKind::kOriNet, true, Precision::kBf16); });
  EXPECT_NE(e.find("precision bf16 needs a CPU with AVX-512"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

// The authors' conversions: AffNet's up-is-up shape has determinant 1 and a
// zero upper-right entry; OriNet's rotation turns (1, 0) by -angle.
TEST(FrameNetwork, OutputConversions) {
  const float x[3] = {0.3f, -0.2f, -0.1f};
  const PatchFrame a = AffNetShape(x);
  EXPECT_NEAR(a.a * a.d - a.b * a.c, 1.0, 1e-5);
  EXPECT_EQ(a.b, 0.0f);
  EXPECT_GT(a.a, 0.0f);
  const float y[2] = {1.0f, 0.0f};
  EXPECT_NEAR(OriNetAngle(y), M_PI / 2, 1e-6);
  const PatchFrame r = OriNetRotation(M_PI / 2);
  EXPECT_NEAR(r.a, 0, 1e-6);
  EXPECT_NEAR(r.c, -1, 1e-6);
  const PatchFrame p = Multiply(a, r);
  EXPECT_NEAR(p.a, a.a * r.a + a.b * r.c, 1e-6);
  EXPECT_GT(FrameNetworkMultiplyAddsPerPatch(FrameNetworkKind::kOriNet), 9e6);
}

// A state dict of another network is refused in one line naming the file.
TEST(FrameNetwork, WrongWeightsAreAOneLineError) {
  StateDict d = RandomFrameWeights(FrameNetworkKind::kAffNet, 1);
  const std::string e = testing::ErrorOf([&] { FrameNetwork(FrameNetworkKind::kOriNet, d, NetworkOptions{}, "w.pth"); });
  EXPECT_NE(e.find("w.pth: 'features.19.weight' has the wrong shape"), std::string::npos) << e;
  d.erase("features.3.weight");
  const std::string missing = testing::ErrorOf([&] { FrameNetwork(FrameNetworkKind::kAffNet, d, NetworkOptions{}, "w.pth"); });
  EXPECT_NE(missing.find("no 'features.3.weight'"), std::string::npos) << missing;
}

}  // namespace
}  // namespace geodesc
