#include "features/hloc_feature_file.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include <filesystem>
#include <limits>

#include "support/error_of.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

FeatureSet Sample(int n, uint64_t seed) {
  FeatureSet f;
  f.image_width = 640;
  f.image_height = 480;
  cv::RNG rng(seed);
  for (int i = 0; i < n; ++i)
    f.keypoints.push_back({rng.uniform(0.f, 640.f), rng.uniform(0.f, 480.f), rng.uniform(1.f, 9.f),
                           rng.uniform(-3.f, 3.f), rng.uniform(0.f, 0.1f), 0});
  f.descriptors.create(n, 128, CV_32F);
  rng.fill(f.descriptors, cv::RNG::NORMAL, 0, 1);
  for (int i = 0; i < n; ++i) f.descriptors.row(i) /= cv::norm(f.descriptors.row(i));
  return f;
}

// A dataset read back with the HDF5 library: its shape and float values.
std::pair<std::vector<hsize_t>, std::vector<float>> ReadFloats(hid_t file, const std::string& name) {
  int rank = 0;
  EXPECT_GE(H5LTget_dataset_ndims(file, name.c_str(), &rank), 0) << name;
  std::vector<hsize_t> dims(rank);
  H5T_class_t cls;
  size_t type_size;
  EXPECT_GE(H5LTget_dataset_info(file, name.c_str(), dims.data(), &cls, &type_size), 0) << name;
  size_t count = 1;
  for (hsize_t d : dims) count *= d;
  std::vector<float> v(std::max<size_t>(count, 1));
  EXPECT_GE(H5LTread_dataset_float(file, name.c_str(), v.data()), 0) << name;
  v.resize(count);
  return {dims, v};
}

TEST(HlocFeatureFile, WritesHlocsLayout) {
  testing::ScopedTempDir dir;
  const std::string path = dir.path() + "/features.h5";
  const FeatureSet a = Sample(5, 1);
  FeatureSet b = Sample(3, 2);
  b.descriptors.create(3, 128, CV_8U);  // quantised features
  cv::randu(b.descriptors, 0, 256);
  {
    HlocFeatureWriter w(path);
    w.Add("a.png", a);
    w.Add("sub/dir/b.jpg", b);
    w.Add("empty.png", FeatureSet{});
    EXPECT_FALSE(fs::exists(path));  // nothing under the final name before Commit
    w.Commit();
  }
  ASSERT_TRUE(fs::exists(path));
  for (const auto& e : fs::directory_iterator(dir.path())) EXPECT_EQ(e.path().filename(), "features.h5");
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  auto [kd, kp] = ReadFloats(file, "a.png/keypoints");
  ASSERT_EQ(kd, (std::vector<hsize_t>{5, 2}));
  EXPECT_EQ(kp[2 * 3], a.keypoints[3].x);
  EXPECT_EQ(kp[2 * 3 + 1], a.keypoints[3].y);
  // Descriptors are D x N: element (d, i) is descriptor i's component d.
  auto [dd, dv] = ReadFloats(file, "a.png/descriptors");
  ASSERT_EQ(dd, (std::vector<hsize_t>{128, 5}));
  EXPECT_EQ(dv[7 * 5 + 2], a.descriptors.at<float>(2, 7));
  EXPECT_EQ(ReadFloats(file, "a.png/scales").second[4], a.keypoints[4].scale);
  EXPECT_EQ(ReadFloats(file, "a.png/oris").second[1], a.keypoints[1].orientation);
  EXPECT_EQ(ReadFloats(file, "a.png/scores").second[0], a.keypoints[0].response);
  int size[2] = {0, 0};
  ASSERT_GE(H5LTread_dataset_int(file, "a.png/image_size", size), 0);
  EXPECT_EQ(size[0], 640);
  EXPECT_EQ(size[1], 480);
  // uint8 features: de-quantised unit rows; a name with '/' is a nested group.
  auto [bd, bv] = ReadFloats(file, "sub/dir/b.jpg/descriptors");
  ASSERT_EQ(bd, (std::vector<hsize_t>{128, 3}));
  const cv::Mat want = FloatDescriptors(b);
  EXPECT_FLOAT_EQ(bv[10 * 3 + 1], want.at<float>(1, 10));
  EXPECT_EQ(ReadFloats(file, "empty.png/keypoints").first, (std::vector<hsize_t>{0, 2}));
  EXPECT_EQ(ReadFloats(file, "empty.png/descriptors").first, (std::vector<hsize_t>{128, 0}));
  H5Fclose(file);
}

TEST(HlocFeatureFile, FailuresLeaveNoFile) {
  testing::ScopedTempDir dir;
  const std::string path = dir.path() + "/f.h5";
  {
    HlocFeatureWriter w(path);
    w.Add("a.png", Sample(2, 3));
    EXPECT_NE(testing::ErrorOf([&] { w.Add("a.png", Sample(2, 4)); }).find("given twice"), std::string::npos);
    EXPECT_NE(testing::ErrorOf([&] { w.Add("/abs.png", Sample(2, 4)); }).find("bad image name"), std::string::npos);
  }  // destroyed without Commit
  EXPECT_TRUE(fs::is_empty(dir.path()));
  EXPECT_NE(testing::ErrorOf([&] { HlocFeatureWriter w(dir.path() + "/missing/f.h5"); }).find("cannot create HDF5 file"),
            std::string::npos);
}

// hloc's matchers would read a NaN row as every row's nearest neighbour.
TEST(HlocFeatureFile, RefusesNonFiniteDescriptors) {
  testing::ScopedTempDir dir;
  HlocFeatureWriter w(dir.path() + "/f.h5");
  FeatureSet f = Sample(2, 3);
  f.descriptors.at<float>(1, 0) = std::numeric_limits<float>::infinity();
  EXPECT_NE(testing::ErrorOf([&] { w.Add("a.png", f); }).find("a.png: descriptor 1 holds a non-finite value"),
            std::string::npos);
  EXPECT_NO_THROW(w.Add("a.png", Sample(2, 3)));  // the refused image was not taken
}

}  // namespace
}  // namespace geodesc
