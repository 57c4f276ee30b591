#include "util/hdf5_writer.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include <filesystem>

#include "support/error_of.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

TEST(Hdf5Writer, WritesNestedGroupsAndCommitsOnce) {
  testing::ScopedTempDir dir;
  const std::string path = dir.path() + "/x.h5";
  const int32_t v[3] = {4, -1, 9};
  {
    Hdf5Writer w(path);
    w.WriteGroup("a/b", {{"v", {3}, Hdf5Dataset::Type::kInt32, v}, {"empty", {0, 2}, Hdf5Dataset::Type::kFloat32}});
    EXPECT_NE(testing::ErrorOf([&] { w.WriteGroup("a/b", {}); }).find("cannot create group"), std::string::npos);
    w.Commit();
    EXPECT_NE(testing::ErrorOf([&] { w.Commit(); }).find("already committed"), std::string::npos);
  }
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  int back[3] = {0, 0, 0};
  ASSERT_GE(H5LTread_dataset_int(file, "a/b/v", back), 0);
  EXPECT_EQ(back[2], 9);
  hsize_t dims[2] = {9, 9};
  H5T_class_t cls;
  size_t size;
  ASSERT_GE(H5LTget_dataset_info(file, "a/b/empty", dims, &cls, &size), 0);
  EXPECT_EQ(dims[0], 0u);
  EXPECT_EQ(dims[1], 2u);
  H5Fclose(file);
  for (const auto& e : fs::directory_iterator(dir.path())) EXPECT_EQ(e.path().filename(), "x.h5");
}

}  // namespace
}  // namespace geodesc
