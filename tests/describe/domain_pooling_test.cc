#include "describe/domain_pooling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "describe/feature_extractor.h"
#include "network/l2net.h"
#include "network/model_file.h"
#include "support/error_of.h"
#include "support/test_images.h"

namespace geodesc {
namespace {

TEST(DomainPooling, FactorsAreSymmetricInLogScale) {
  DomainPoolingOptions o;
  EXPECT_EQ(o.Factors(), std::vector<double>{1.0});
  o.sizes = 5;
  o.step_log2 = 0.25;
  const std::vector<double> f = o.Factors();
  ASSERT_EQ(f.size(), 5u);
  EXPECT_NEAR(f[0], std::exp2(-0.5), 1e-12);
  EXPECT_NEAR(f[2], 1.0, 1e-12);
  EXPECT_NEAR(f[4], std::exp2(0.5), 1e-12);
  o.sizes = 2;
  EXPECT_NEAR(o.Factors()[0] * o.Factors()[1], 1.0, 1e-12);
  o.sizes = 3;
  o.step_log2 = 0.5;
  EXPECT_NEAR(o.Factors()[2], std::sqrt(2.0), 1e-12);
}

TEST(DomainPooling, BadOptionsAreRejected) {
  DomainPoolingOptions o;
  o.sizes = 0;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("--domain-pooling"), std::string::npos);
  o.sizes = 3;
  o.step_log2 = 0;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("--pooling-step"), std::string::npos);
  ExtractionOptions e;
  e.kind = DescriptorKind::kSift;
  e.pooling.sizes = 3;
  EXPECT_NE(testing::ErrorOf([&] { e.Check(); }).find("patch descriptor"), std::string::npos);
}

TEST(DomainPooling, KeypointsRepeatKeypointByKeypoint) {
  Keypoints k(2);
  k[0].x = 10, k[0].scale = 2, k[0].orientation = 0.5f;
  k[1].x = 20, k[1].scale = 4;
  DomainPoolingOptions o;
  o.sizes = 3;
  const Keypoints p = PoolingKeypoints(k, o);
  ASSERT_EQ(p.size(), 6u);
  for (int s = 0; s < 3; ++s) {
    EXPECT_EQ(p[s].x, 10);
    EXPECT_EQ(p[s].orientation, 0.5f);
    EXPECT_NEAR(p[s].scale, 2 * o.Factors()[s], 1e-6);
    EXPECT_EQ(p[3 + s].x, 20);
    EXPECT_NEAR(p[3 + s].scale, 4 * o.Factors()[s], 1e-6);
  }
}

TEST(DomainPooling, RowsAreAveragedAndRenormalised) {
  // Two keypoints, two sizes, dim 2: (3, 0) + (0, 4) -> (0.6, 0.8); zeros stay zero.
  const float rows[] = {3, 0, 0, 4, 0, 0, 0, 0};
  const cv::Mat p = PoolDescriptorRows(rows, 2, 2, 2);
  EXPECT_NEAR(p.at<float>(0, 0), 0.6f, 1e-6);
  EXPECT_NEAR(p.at<float>(0, 1), 0.8f, 1e-6);
  EXPECT_EQ(p.at<float>(1, 0), 0.0f);
  EXPECT_EQ(p.at<float>(1, 1), 0.0f);
}

// The extractor's pooled descriptors are the normalised means of its plain
// descriptors of the same keypoints at the scaled windows.
TEST(DomainPooling, ExtractorPoolsItsOwnDescriptors) {
  const std::string dir = testing::MakeTempDir("domain_pooling");
  WriteModelFile(dir + "/m.gdm", RandomL2NetModel(3, 12.0), true);
  const cv::Mat image = testing::TexturedImage(320, 240, 5);
  ExtractionOptions plain;
  plain.model_path = dir + "/m.gdm";
  plain.detector.max_keypoints = 200;
  plain.network.device = Device::kCpu;
  plain.network.precision = Precision::kFp32;  // bf16 rounds differently by batch
  FeatureExtractor base(plain);
  const FeatureSet detected = base.Extract(image);
  ASSERT_GT(detected.size(), 50u);

  ExtractionOptions pooled_options = plain;
  pooled_options.pooling.sizes = 3;
  FeatureExtractor pooled(pooled_options);
  const FeatureSet p = pooled.Describe(image, detected.keypoints);
  ASSERT_EQ(p.size(), detected.size());
  const FeatureSet q = pooled.Extract(image);  // detection is unchanged by pooling
  ASSERT_EQ(q.size(), detected.size());
  EXPECT_EQ(cv::norm(p.descriptors, q.descriptors, cv::NORM_INF), 0.0);

  cv::Mat sum = cv::Mat::zeros(static_cast<int>(detected.size()), 128, CV_32F);
  for (double f : pooled_options.pooling.Factors()) {
    Keypoints k = detected.keypoints;
    for (Keypoint& x : k) x.scale = static_cast<float>(x.scale * f);
    sum += base.Describe(image, k).descriptors;
  }
  double worst = 0, moved = 0;
  for (int r = 0; r < sum.rows; ++r) {
    cv::Mat expected = sum.row(r) / cv::norm(sum.row(r));
    worst = std::max(worst, cv::norm(expected, p.descriptors.row(r), cv::NORM_INF));
    moved += cv::norm(detected.descriptors.row(r), p.descriptors.row(r));
    EXPECT_NEAR(cv::norm(p.descriptors.row(r)), 1.0, 1e-5);
  }
  EXPECT_LT(worst, 1e-4);                   // batch order may differ in the last bits
  EXPECT_GT(moved / sum.rows, 1e-3);        // and pooling did change the descriptors
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace geodesc
