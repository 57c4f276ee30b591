#include "training/autocast.h"

#include <ATen/autocast_mode.h>
#include <filesystem>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "network/l2net.h"
#include "network/model_file.h"
#include "support/cpu_skip.h"
#include "support/test_images.h"
#include "support/tiny_scene.h"
#include "training/step_benchmark.h"
#include "util/error.h"

namespace geodesc {
namespace {

torch::ScalarType ConvOutputType() {
  torch::Tensor x = torch::randn({1, 1, 8, 8}), w = torch::randn({2, 1, 3, 3});
  return torch::conv2d(x, w).scalar_type();
}

TEST(ScopedAutocast, Bf16RunsConvolutionsInBf16AndRestoresTheState) {
  GEODESC_SKIP_WITHOUT_BF16();
  EXPECT_EQ(ConvOutputType(), torch::kFloat32);
  {
    ScopedAutocast fp32(Precision::kFp32);
    EXPECT_EQ(ConvOutputType(), torch::kFloat32);
  }
  {
    ScopedAutocast bf16(Precision::kBf16);
    EXPECT_EQ(ConvOutputType(), torch::kBFloat16);
    {
      ScopedAutocast nested(Precision::kBf16);
      EXPECT_EQ(ConvOutputType(), torch::kBFloat16);
    }
    EXPECT_TRUE(at::autocast::is_cpu_enabled());  // the inner guard leaves the outer one on
  }
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
  EXPECT_EQ(ConvOutputType(), torch::kFloat32);
  EXPECT_THROW(ScopedAutocast(Precision::kAuto), Error);
}

TEST(StepBenchmark, TimesBothPrecisionsAndBf16StaysCloseToFp32) {
  StepBenchmarkOptions o;
  o.config.match_sets = 2;
  o.config.set_size = 8;
  o.repeats = 1;
  StepBenchmarkResult r = BenchmarkTrainSteps(o);
  EXPECT_EQ(r.patches_per_step, 32);
  EXPECT_GT(r.fp32_seconds, 0);
  EXPECT_EQ(r.bf16_skipped, Bf16Unavailable(HostCpu()));
  if (!r.bf16_skipped.empty()) {  // fp32 measured, bf16 skipped with its reason
    EXPECT_EQ(r.bf16_seconds, 0);
    GTEST_SKIP() << "fp32 measured; bf16 skipped: " << r.bf16_skipped;
  }
  EXPECT_GT(r.bf16_seconds, 0);
  // bf16 keeps about 3 significant digits: the losses and the unit
  // descriptors of the same weights agree to about that.
  EXPECT_EQ(r.batch_source, "synthetic");
  EXPECT_NEAR(r.bf16_loss, r.fp32_loss, 0.05 * r.fp32_loss);
  EXPECT_GT(r.gradient_cosine, 0.98);
  EXPECT_NEAR(r.gradient_norm_ratio, 1.0, 0.1);
  EXPECT_GT(r.descriptor_cosine_min, 0.98);
  EXPECT_GT(r.descriptor_cosine_mean, 0.999);
  EXPECT_LE(r.descriptor_cosine_mean, 1.0 + 1e-5);  // unit vectors: normalised in fp32 under autocast too
}

// Trained weights on a real batch: the mode that checks a run's bf16 steps.
TEST(StepBenchmark, TakesItsBatchFromPreparedScenesAndItsWeightsFromAModel) {
  const std::string dir = testing::MakeTempDir("step_bench");
  testing::WriteTinyScene(dir + "/a", "a", 40, 3, 1);
  WriteModelFile(dir + "/m.gdm", RandomL2NetModel(3, 5.0), true);
  StepBenchmarkOptions o;
  o.config.match_sets = 2;
  o.config.set_size = 8;
  o.repeats = 1;
  o.model_path = dir + "/m.gdm";
  o.data_dirs = {dir + "/a"};
  StepBenchmarkResult r = BenchmarkTrainSteps(o);
  EXPECT_EQ(r.batch_source, "a");
  EXPECT_EQ(r.patches_per_step, 32);
  EXPECT_GT(r.fp32_loss, 0);
  if (r.bf16_skipped.empty()) {
    EXPECT_NEAR(r.bf16_loss, r.fp32_loss, 0.05 * r.fp32_loss);
    EXPECT_GT(r.gradient_cosine, 0.98);
  }
  o.model_path = dir + "/missing.gdm";
  EXPECT_THROW(BenchmarkTrainSteps(o), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace geodesc
