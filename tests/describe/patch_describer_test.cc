// Ready-cut patches through the learned describer: the input blur that makes
// sharp patches look like a model's training patches.
#include "describe/patch_describer.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "network/l2net.h"
#include "network/model_file.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {

// A column of `count` random side x side patches, as the describers take them.
cv::Mat RandomPatchColumn(int count, int side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> value(0, 255);
  cv::Mat column(count * side, side, CV_8U);
  for (int y = 0; y < column.rows; ++y)
    for (int x = 0; x < column.cols; ++x) column.at<uint8_t>(y, x) = static_cast<uint8_t>(value(rng));
  return column;
}

NetworkOptions CpuNetwork() {
  NetworkOptions net;
  net.device = Device::kCpu;
  return net;
}

TEST(ModelInputBlur, TrainingBlurInInputPixels) {
  ModelFile m = RandomL2NetModel(1, 21.21);
  m.level_blur = 1.0;
  EXPECT_NEAR(ModelInputBlur(m), 32.0 / 21.21, 1e-9);  // 1.51 px
  m.level_blur = 0.5;
  EXPECT_NEAR(ModelInputBlur(m), 16.0 / 21.21, 1e-9);
  m.level_blur = 0;
  EXPECT_NE(testing::ErrorOf([&] { ModelInputBlur(m); }).find("no window k or level blur"), std::string::npos);
}

// A patch blurred by the describer gives (up to 8-bit rounding) the
// descriptor of the same patch blurred beforehand, and not the sharp patch's.
TEST(PatchDescriber, InputBlurEqualsBlurringThePatchFirst) {
  testing::ScopedTempDir dir;
  const std::string model = dir.path() + "/m.gdm";
  WriteModelFile(model, RandomL2NetModel(3, 21.21), true);
  const cv::Mat column = RandomPatchColumn(4, 32, 5);
  const NetworkOptions net = CpuNetwork();
  PatchDescriber plain(DescriptorKind::kGeoDesc, model, net, false), blurred(DescriptorKind::kGeoDesc, model, net, false);
  blurred.SetInputBlur(1.5);
  // 32x32 patches: the resize is the identity, so the blur comes right after.
  cv::Mat by_hand(column.size(), CV_8U);
  for (int k = 0; k < 4; ++k) {
    cv::Mat f, g;
    column.rowRange(k * 32, (k + 1) * 32).convertTo(f, CV_32F);
    cv::GaussianBlur(f, g, cv::Size(0, 0), 1.5, 1.5, cv::BORDER_REFLECT_101);
    g.convertTo(by_hand.rowRange(k * 32, (k + 1) * 32), CV_8U);
  }
  const cv::Mat sharp = plain.Describe(column), soft = blurred.Describe(column), first = plain.Describe(by_hand);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(cv::norm(soft.row(k)), 1.0, 1e-4);
    EXPECT_GT(soft.row(k).dot(first.row(k)), 0.99) << "patch " << k;
    EXPECT_LT(soft.row(k).dot(sharp.row(k)), 0.95) << "the blur changed little for patch " << k;
  }
}

// Each patch is blurred on its own: its descriptor does not depend on the
// patches stacked above and below it (a blur over a row range of the column
// would read them, and neighbouring HPatches patches correspond too).
TEST(PatchDescriber, InputBlurDoesNotReadNeighbouringPatches) {
  testing::ScopedTempDir dir;
  const std::string model = dir.path() + "/m.gdm";
  WriteModelFile(model, RandomL2NetModel(3, 21.21), true);
  const NetworkOptions net = CpuNetwork();
  for (const int side : {32, 65}) {
    const cv::Mat a = RandomPatchColumn(3, side, 7);
    cv::Mat b = a.clone();
    b.rowRange(side, 2 * side).setTo(cv::Scalar(0));  // another middle patch
    for (const DescriptorKind kind : {DescriptorKind::kGeoDesc, DescriptorKind::kSift}) {
      PatchDescriber describer(kind, model, net, false);
      describer.SetInputBlur(1.5);
      const cv::Mat da = describer.Describe(a), db = describer.Describe(b);
      for (const int k : {0, 2})
        EXPECT_LT(cv::norm(da.row(k), db.row(k)), 1e-6) << "side " << side << ", kind " << static_cast<int>(kind)
                                                          << ", patch " << k;
    }
  }
}

}  // namespace
}  // namespace geodesc
