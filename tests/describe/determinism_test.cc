// Determinism (docs/RELIABILITY.md): the same image, model and precision give
// bit-identical descriptors on the CPU across runs, network thread counts and
// OpenMP thread counts (patch cropping); across batch sizes they agree within
// a documented tolerance.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "describe/feature_extractor.h"
#include "network/l2net.h"
#include "network/model_file.h"
#include "support/test_images.h"

namespace geodesc {
namespace {

class Determinism : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::MakeTempDir("determinism");
    WriteModelFile(dir_ + "/m.gdm", RandomL2NetModel(4, 12.0), true);
    image_ = testing::TexturedImage(320, 240, 9);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }

  static FeatureSet Run(int threads, int omp_threads, int batch, bool quantize = false,
                        Precision precision = Precision::kAuto) {
    ExtractionOptions o;
    o.model_path = dir_ + "/m.gdm";
    o.detector.max_keypoints = 300;
    o.network.threads = threads;
    o.network.batch_size = batch;
    o.network.precision = precision;
    o.network.device = Device::kCpu;
    o.quantize = quantize;
    const int saved = omp_get_max_threads();
    omp_set_num_threads(omp_threads);
    FeatureSet f = FeatureExtractor(o).Extract(image_);
    omp_set_num_threads(saved);
    return f;
  }
  static bool BitIdentical(const FeatureSet& a, const FeatureSet& b) {
    if (a.size() != b.size() || a.descriptors.size() != b.descriptors.size() ||
        a.descriptors.type() != b.descriptors.type())
      return false;
    const size_t bytes = a.descriptors.total() * a.descriptors.elemSize();
    return std::memcmp(a.descriptors.data, b.descriptors.data, bytes) == 0 &&
           std::memcmp(a.keypoints.data(), b.keypoints.data(), a.size() * sizeof(Keypoint)) == 0;
  }

  static std::string dir_;
  static cv::Mat image_;
};
std::string Determinism::dir_;
cv::Mat Determinism::image_;

TEST_F(Determinism, SameRunTwiceIsBitIdentical) {
  FeatureSet a = Run(1, 1, 512), b = Run(1, 1, 512);
  ASSERT_EQ(a.size(), 300u);
  EXPECT_TRUE(BitIdentical(a, b));
}

TEST_F(Determinism, ThreadCountsDoNotChangeDescriptors) {
  FeatureSet one = Run(1, 1, 512);
  for (int threads : {2, 4}) {
    EXPECT_TRUE(BitIdentical(one, Run(threads, 1, 512))) << threads << " network threads";
    EXPECT_TRUE(BitIdentical(one, Run(1, threads, 512))) << threads << " OpenMP threads";
    EXPECT_TRUE(BitIdentical(one, Run(threads, threads, 512))) << threads << " threads each";
  }
}

// The batch size is not bit-neutral: LibTorch picks other convolution kernels
// (summation orders) for other batch shapes. The documented tolerance: the
// same keypoints, descriptors within 1e-5 in fp32 and 2e-3 in bf16 (its 8-bit
// mantissa; measured up to 4.4e-4) (max abs, unit-norm 128-d), and identical
// uint8 quantised descriptors but for rare +-1 rounding flips. The default
// frames come from a network too (ours-affnet), whose batch shapes do the same
// to the frames: the same positions; shapes, orientations (radians) and
// scales (relative) within 1e-5 (fp32) and 1e-2 (bf16).
TEST_F(Determinism, BatchSizeChangesDescriptorsOnlyWithinTolerance) {
  for (Precision precision : {Precision::kFp32, Precision::kAuto}) {
    const bool bf16 = ResolvePrecision(precision, false) == Precision::kBf16;
    const double tolerance = bf16 ? 2e-3 : 1e-5;
    FeatureSet whole = Run(2, 2, 512, false, precision);
    for (int batch : {1, 7, 64}) {
      FeatureSet b = Run(2, 2, batch, false, precision);
      ASSERT_EQ(b.size(), whole.size());
      double shape_diff = 0;
      size_t shaped = 0;
      for (size_t i = 0; i < b.size(); ++i) {
        const Keypoint &k = b.keypoints[i], &w = whole.keypoints[i];
        ASSERT_TRUE(k.x == w.x && k.y == w.y) << i;
        // The scale and orientation the shape was folded with move with it (relative to the scale).
        shape_diff = std::max({shape_diff, std::abs(double(k.scale) - w.scale) / w.scale,
                               std::abs(std::remainder(double(k.orientation) - w.orientation, 2 * M_PI)),
                               std::abs(double(k.shape_xx) - w.shape_xx),
                               std::abs(double(k.shape_xy) - w.shape_xy), std::abs(double(k.shape_yy) - w.shape_yy)});
        shaped += w.HasAffineShape();
      }
      EXPECT_GT(shaped, b.size() / 2) << "the default frames are affine shapes";
      EXPECT_LT(shape_diff, bf16 ? 1e-2 : 1e-5) << "batch " << batch;
      const double diff = cv::norm(b.descriptors, whole.descriptors, cv::NORM_INF);
      std::cout << (bf16 ? "bf16" : "fp32") << " batch " << batch << " vs 512: max |difference| " << diff << "\n";
      EXPECT_LT(diff, tolerance) << "batch " << batch;
    }
  }
}

TEST_F(Determinism, QuantizedDescriptorsToo) {
  FeatureSet a = Run(1, 1, 512, true), b = Run(4, 4, 512, true);
  ASSERT_TRUE(a.quantized());
  EXPECT_TRUE(BitIdentical(a, b));
}

}  // namespace
}  // namespace geodesc
