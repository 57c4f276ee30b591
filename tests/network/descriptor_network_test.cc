// The inference backends (optimised TorchScript graph, oneDNN bf16, functional)
// against the training module in eval mode on the same patches.
#include "network/descriptor_network.h"

#include <gtest/gtest.h>

#include <random>

#include "features/patch_sampler.h"
#include "network/l2net.h"
#include "support/cpu_skip.h"
#include "support/error_of.h"

namespace geodesc {
namespace {

// A random model with non-trivial BatchNorm statistics.
ModelFile StatisticsModel() {
  ModelFile m = RandomL2NetModel(11, kPaperWindowK);
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> mean(-0.3f, 0.3f), var(0.2f, 3.0f);
  for (int i = 0; i < 6; ++i) {
    for (float& v : m.tensors["bn" + std::to_string(i) + ".running_mean"].values) v = mean(rng);
    for (float& v : m.tensors["bn" + std::to_string(i) + ".running_var"].values) v = var(rng);
  }
  return m;
}

class BackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = StatisticsModel();
    L2Net net;
    LoadL2Net(model_, net);
    net->eval();
    torch::manual_seed(2);
    input_ = torch::randn({21, 1, 32, 32});
    torch::NoGradGuard g;
    expected_ = net->forward(input_).contiguous();
  }
  // Describes the 21 patches in batches of 8, the last one partial (few: the
  // Zen 2 check runs this under an emulator).
  torch::Tensor Run(bool optimize, Precision precision, std::string* backend = nullptr) {
    NetworkOptions o;
    o.batch_size = 8;
    o.device = Device::kCpu;
    o.optimize = optimize;
    o.precision = precision;
    DescriptorNetwork network(model_, o);
    if (backend) *backend = network.backend_name();
    torch::Tensor out = torch::empty({21, 128});
    network.Describe(input_.data_ptr<float>(), 21, out.data_ptr<float>());
    return out;
  }
  ModelFile model_;
  torch::Tensor input_, expected_;
};

TEST_F(BackendTest, OptimisedFp32EqualsModule) {
  std::string backend;
  torch::Tensor out = Run(true, Precision::kFp32, &backend);
  EXPECT_NE(backend.find("optimised"), std::string::npos) << backend;
  EXPECT_LT((out - expected_).abs().max().item<float>(), 1e-4);
  EXPECT_LT((out.norm(2, 1) - 1).abs().max().item<float>(), 1e-5);
}

TEST_F(BackendTest, FunctionalFp32EqualsModule) {
  torch::Tensor out = Run(false, Precision::kFp32);
  EXPECT_LT((out - expected_).abs().max().item<float>(), 1e-4);
}

// bf16 has an 8-bit mantissa: descriptors agree to a cosine of ~0.9999, not to 1e-4.
TEST_F(BackendTest, Bf16IsCloseToModule) {
  GEODESC_SKIP_WITHOUT_BF16();
  for (bool optimize : {true, false}) {
    torch::Tensor out = Run(optimize, Precision::kBf16);
    torch::Tensor cosine = (out * expected_).sum(1);
    EXPECT_GT(cosine.min().item<float>(), 0.999) << "optimize " << optimize;
    EXPECT_LT((out.norm(2, 1) - 1).abs().max().item<float>(), 1e-5);  // still unit vectors (fp32 normalisation)
    EXPECT_GT((out - expected_).abs().max().item<float>(), 0.0f);     // and really computed in bf16
  }
}

// Where oneDNN has no bf16 kernels an explicit bf16 is refused in one line
// when the network is built (LibTorch's own check throws deep inside the first
// call, with a stack trace), and auto resolves to fp32.
TEST_F(BackendTest, Bf16RefusedWhereTheCpuCannotRunIt) {
  GEODESC_SKIP_WITH_BF16();
  EXPECT_EQ(ResolvePrecision(Precision::kAuto, false), Precision::kFp32);
  for (bool optimize : {true, false}) {
    const std::string e = testing::ErrorOf([&] { Run(optimize, Precision::kBf16); });
    EXPECT_NE(e.find("precision bf16 needs a CPU with AVX-512"), std::string::npos) << e;
    EXPECT_NE(e.find("lacks avx512bw"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  EXPECT_LT((Run(true, Precision::kAuto) - expected_).abs().max().item<float>(), 1e-4);  // fp32
}

// Dropout (TrainConfig::dropout) acts in training only: the model a run
// exports describes as the paper's tower does.
TEST(L2NetDropout, ActsInTrainingModeOnly) {
  ModelFile m = StatisticsModel();
  L2Net plain, dropped;
  LoadL2Net(m, plain);
  LoadL2Net(m, dropped);
  dropped->dropout_rate = 0.3;
  torch::manual_seed(4);
  torch::Tensor x = torch::randn({16, 1, 32, 32});
  torch::NoGradGuard g;
  plain->eval();
  dropped->eval();
  EXPECT_TRUE(torch::equal(plain->forward(x), dropped->forward(x)));
  plain->train();
  dropped->train();
  EXPECT_TRUE(torch::equal(plain->forward(x), plain->forward(x)));  // batch statistics alone: deterministic
  torch::Tensor a = dropped->forward(x), b = dropped->forward(x);
  EXPECT_FALSE(torch::allclose(a, b, 1e-3, 1e-3));  // a new mask each call
  EXPECT_FALSE(torch::allclose(a, plain->forward(x), 1e-3, 1e-3));
}

TEST(Precision, Parse) {
  EXPECT_EQ(ParsePrecision("fp32"), Precision::kFp32);
  EXPECT_EQ(ParsePrecision("bf16"), Precision::kBf16);
  EXPECT_EQ(ParsePrecision("auto"), Precision::kAuto);
  EXPECT_EQ(PrecisionName(Precision::kBf16), "bf16");
  EXPECT_EQ(ResolvePrecision(Precision::kAuto, true), Precision::kFp32);
  EXPECT_EQ(ResolvePrecision(Precision::kFp32, false), Precision::kFp32);
  EXPECT_NE(ResolvePrecision(Precision::kAuto, false), Precision::kAuto);
  EXPECT_NE(testing::ErrorOf([] { ParsePrecision("int8"); }).find("not available"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([] { ParsePrecision("fp8"); }).find("unknown precision"), std::string::npos);
}

TEST(Flops, TowerMultiplyAdds) {
  // 32x32 x (32x1 + 32x32) x 9, 16x16 x (64x32 + 64x64) x 9, 8x8 x (128x64 + 128x128) x 9, 64 x 128 x 128.
  const double expected = 1024.0 * (32 + 1024) * 9 + 256.0 * (2048 + 4096) * 9 + 64.0 * (8192 + 16384) * 9 +
                          64.0 * 128 * 128;
  EXPECT_DOUBLE_EQ(L2NetMultiplyAddsPerPatch(), expected);
  EXPECT_NEAR(L2NetMultiplyAddsPerPatch() * 2 / 1e6, 78.2, 0.1);  // ~78 MFLOP per patch (the figure)
}

}  // namespace
}  // namespace geodesc
