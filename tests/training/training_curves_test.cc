#include "training/training_curves.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "support/test_images.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {

TEST(TrailingMean, AveragesTheLastFiniteValues) {
  std::vector<double> m = TrailingMean({NAN, 1, 3, NAN, 5, 7}, 2);
  ASSERT_EQ(m.size(), 6u);
  EXPECT_TRUE(std::isnan(m[0]));  // nothing seen yet
  EXPECT_DOUBLE_EQ(m[1], 1);
  EXPECT_DOUBLE_EQ(m[2], 2);
  EXPECT_DOUBLE_EQ(m[3], 2);      // a gap repeats the last mean
  EXPECT_DOUBLE_EQ(m[4], 4);      // (3 + 5) / 2: the window counts finite values
  EXPECT_DOUBLE_EQ(m[5], 6);
  EXPECT_DOUBLE_EQ(TrailingMean({4, 8}, 100)[1], 6);
}

TEST(TrainingCurves, DrawsThreePanelsFromALog) {
  const std::string dir = testing::MakeTempDir("curves");
  std::string csv = "step,loss,e1,e2,lr,patches_per_s,val_fpr95,val_accuracy\n";
  for (int s = 1; s <= 300; ++s) {
    csv += std::to_string(s) + "," + std::to_string(1.0 / s) + "," + std::to_string(0.5 / s) + ",0,0.001,900,";
    csv += s % 100 == 0 ? std::to_string(0.01 / s) + "," + std::to_string(0.9 + s / 10000.0) + "\n" : ",\n";
  }
  csv += "301,0.1";  // a row cut off by a kill is skipped
  WriteFileAtomic(dir + "/log.csv", csv);
  DrawTrainingCurves(dir + "/log.csv", dir + "/curves.png", 50);
  cv::Mat png = cv::imread(dir + "/curves.png");
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 900);
  EXPECT_EQ(png.rows, 360 + 260 + 260);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace geodesc
