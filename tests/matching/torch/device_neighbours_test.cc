#include "matching/torch/device_neighbours.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <torch/cuda.h>

#include "support/random_descriptors.h"
#include "util/error.h"

namespace geodesc {
namespace {

using testing::RandomUnitRows;

// Equal within 1e-4, or both infinite (no such neighbour).
void ExpectNear(float got, float want) {
  if (std::isinf(want)) EXPECT_EQ(got, want);
  else EXPECT_NEAR(got, want, 1e-4);
}

void ExpectSameTable(const NeighbourTable& got, const NeighbourTable& want) {
  ASSERT_EQ(got.a_nn1.size(), want.a_nn1.size());
  ASSERT_EQ(got.b_nn1.size(), want.b_nn1.size());
  EXPECT_EQ(got.a_nn1, want.a_nn1);
  EXPECT_EQ(got.a_nn2, want.a_nn2);
  EXPECT_EQ(got.b_nn1, want.b_nn1);
  EXPECT_EQ(got.b_nn2, want.b_nn2);
  for (size_t i = 0; i < got.a_d1.size(); ++i) {
    ExpectNear(got.a_d1[i], want.a_d1[i]);
    ExpectNear(got.a_d2[i], want.a_d2[i]);
  }
  for (size_t j = 0; j < got.b_d1.size(); ++j) {
    ExpectNear(got.b_d1[j], want.b_d1[j]);
    ExpectNear(got.b_d2[j], want.b_d2[j]);
  }
}

// The tensor search (here on the CPU device) gives the blocked CPU search's
// table, for blocks of one row, of a few rows and of everything.
TEST(DeviceNeighbours, EqualsTheCpuSearch) {
  const cv::Mat a = RandomUnitRows(301, 32, 1), b = RandomUnitRows(257, 32, 2);
  const NeighbourTable want = TwoNearestNeighbours(a, b, 64);
  for (int64_t elements : {int64_t{1}, int64_t{257 * 7}, int64_t{1} << 26}) {
    SCOPED_TRACE(elements);
    ExpectSameTable(TwoNearestNeighboursOnDevice(a, b, Device::kCpu, elements), want);
  }
}

TEST(DeviceNeighbours, SingleCandidateHasNoSecondNeighbour) {
  const cv::Mat a = RandomUnitRows(5, 8, 3), b = RandomUnitRows(1, 8, 4);
  const NeighbourTable got = TwoNearestNeighboursOnDevice(a, b, Device::kCpu, 2);
  ExpectSameTable(got, TwoNearestNeighbours(a, b, 16));
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(got.a_nn1[i], 0);
    EXPECT_EQ(got.a_nn2[i], -1);
    EXPECT_EQ(got.a_d2[i], std::numeric_limits<float>::infinity());
  }
}

TEST(DeviceNeighbours, EmptySetsGiveAnEmptyTable) {
  const cv::Mat a = RandomUnitRows(4, 8, 5), none(0, 8, CV_32F);
  const NeighbourTable t = TwoNearestNeighboursOnDevice(a, none, Device::kCpu);
  ASSERT_EQ(t.a_nn1.size(), 4u);
  EXPECT_EQ(t.a_nn1[0], -1);
  EXPECT_TRUE(t.b_nn1.empty());
}

// Through MatchDescriptors: the hook replaces the CPU search, same matches.
TEST(DeviceNeighbours, MatchesThroughTheHookEqualTheCpuMatches) {
  const cv::Mat a = RandomUnitRows(200, 16, 6);
  cv::Mat b = RandomUnitRows(180, 16, 7);
  for (int i = 0; i < 80; ++i) {  // noisy copies: true matches
    cv::Mat r = a.row(i) + 0.1 * RandomUnitRows(1, 16, 100 + i);
    r /= cv::norm(r);
    r.copyTo(b.row(i));
  }
  MatchOptions cpu;
  cpu.ratio = 0.9f;
  MatchOptions dev = cpu;
  dev.neighbour_search = [](const cv::Mat& x, const cv::Mat& y) {
    return TwoNearestNeighboursOnDevice(x, y, Device::kCpu, 100);
  };
  const std::vector<Match> want = MatchDescriptors(a, b, cpu), got = MatchDescriptors(a, b, dev);
  ASSERT_GT(want.size(), 50u);
  ASSERT_EQ(got.size(), want.size());
  for (size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].a, want[k].a);
    EXPECT_EQ(got[k].b, want[k].b);
  }
}

TEST(DeviceNeighbours, CpuNeedsNoHookAndMissingCudaIsAnError) {
  EXPECT_FALSE(NeighbourSearchFor(Device::kCpu));
  EXPECT_EQ(MatchingDeviceName(Device::kCpu), "cpu");
  if (!torch::cuda::is_available()) {
    EXPECT_FALSE(NeighbourSearchFor(Device::kAuto));
    EXPECT_THROW(NeighbourSearchFor(Device::kCuda), Error);
  } else {
    EXPECT_TRUE(NeighbourSearchFor(Device::kAuto));
    EXPECT_EQ(MatchingDeviceName(Device::kAuto), "cuda");
  }
}

}  // namespace
}  // namespace geodesc
