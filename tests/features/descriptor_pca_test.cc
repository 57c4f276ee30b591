#include "features/descriptor_pca.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "support/error_of.h"
#include "support/test_images.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {

// Rows with independent coordinates of standard deviations `sigma`, about 1.
cv::Mat Gaussian(const std::vector<double>& sigma, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  cv::Mat m(n, static_cast<int>(sigma.size()), CV_32F);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < m.cols; ++c) m.at<float>(r, c) = static_cast<float>(1.0 + sigma[c] * g(rng));
  return m;
}

TEST(DescriptorPca, FindsTheAxesLargestFirst) {
  const DescriptorPca pca = FitDescriptorPca(Gaussian({0.5, 3.0, 1.0}, 50000, 1), false);
  ASSERT_EQ(pca.input_dim, 3);
  EXPECT_NEAR(pca.eigenvalues[0], 9.0, 0.2);
  EXPECT_NEAR(pca.eigenvalues[1], 1.0, 0.03);
  EXPECT_NEAR(pca.eigenvalues[2], 0.25, 0.01);
  EXPECT_NEAR(std::abs(pca.components.at<float>(0, 1)), 1.0, 1e-2);  // first direction: the x1 axis
  EXPECT_NEAR(std::abs(pca.components.at<float>(1, 2)), 1.0, 1e-2);
  EXPECT_NEAR(pca.mean.at<float>(0), 1.0, 0.05);
}

TEST(DescriptorPca, ProjectsToUnitRowsOfTheAskedDimension) {
  const cv::Mat x = Gaussian(std::vector<double>(16, 1.0), 2000, 2);
  const DescriptorPca pca = FitDescriptorPca(x, false);
  const cv::Mat y = pca.Project(x, 5);
  ASSERT_EQ(y.rows, x.rows);
  ASSERT_EQ(y.cols, 5);
  for (int i = 0; i < y.rows; i += 97) EXPECT_NEAR(cv::norm(y.row(i)), 1.0, 1e-5);
  EXPECT_NE(testing::ErrorOf([&] { pca.Project(x, 17); }).find("dims must be in [1, 16]"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { pca.Project(cv::Mat(3, 8, CV_32F), 4); }).find("N x 16"), std::string::npos);
}

TEST(DescriptorPca, WhiteningEqualisesTheDirections) {
  const cv::Mat x = Gaussian({4.0, 1.0}, 20000, 3);
  auto mean_squares = [&](bool whiten) {
    const cv::Mat y = FitDescriptorPca(x, whiten).Project(x, 2);
    cv::Mat sq = y.mul(y);
    cv::Mat m;
    cv::reduce(sq, m, 0, cv::REDUCE_AVG);
    return std::make_pair(m.at<float>(0), m.at<float>(1));
  };
  const auto plain = mean_squares(false), white = mean_squares(true);
  EXPECT_GT(plain.first, 3 * plain.second);  // about 0.8 against 0.2 on the unit circle
  EXPECT_NEAR(white.first, white.second, 0.05);
}

TEST(DescriptorPca, FileRoundTripAndDamage) {
  const std::string dir = testing::MakeTempDir("pca");
  DescriptorPca pca = FitDescriptorPca(Gaussian(std::vector<double>(8, 1.0), 500, 4), true);
  pca.model_id = "0123456789abcdef";
  pca.images = 3;
  pca.source = "train/x";
  const std::string path = dir + "/m.pca";
  WriteDescriptorPca(path, pca);
  const DescriptorPca back = ReadDescriptorPca(path);
  EXPECT_EQ(back.model_id, pca.model_id);
  EXPECT_EQ(back.input_dim, 8);
  EXPECT_TRUE(back.whiten);
  EXPECT_EQ(back.samples, 500u);
  EXPECT_EQ(back.images, 3u);
  EXPECT_EQ(cv::norm(back.components, pca.components, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(back.mean, pca.mean, cv::NORM_INF), 0.0);
  std::vector<uint8_t> bytes = ReadFileBytes(path);
  bytes[bytes.size() / 2] ^= 1;
  WriteFileAtomic(dir + "/bad.pca", bytes.data(), bytes.size());
  EXPECT_NE(testing::ErrorOf([&] { ReadDescriptorPca(dir + "/bad.pca"); }).find("checksum mismatch"), std::string::npos);
  WriteFileAtomic(dir + "/short.pca", bytes.data(), 10);
  EXPECT_NE(testing::ErrorOf([&] { ReadDescriptorPca(dir + "/short.pca"); }).find("not a geodesc PCA file"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { ReadDescriptorPca(dir + "/none.pca"); }).find("none.pca"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(DescriptorPca, NeedsMoreRowsThanDimensions) {
  EXPECT_NE(testing::ErrorOf([] { FitDescriptorPca(cv::Mat(5, 8, CV_32F, cv::Scalar(0)), false); })
                .find("more descriptors"),
            std::string::npos);
  EXPECT_EQ(DefaultPcaPath("models/geodesc.gdm"), "models/geodesc.pca");
}

}  // namespace
}  // namespace geodesc
