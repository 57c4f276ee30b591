#include "matching/hloc_match_file.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include <filesystem>

#include "support/error_of.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

std::vector<int> ReadInts(hid_t file, const std::string& name, size_t n) {
  std::vector<int> v(std::max<size_t>(n, 1));
  EXPECT_GE(H5LTread_dataset_int(file, name.c_str(), v.data()), 0) << name;
  v.resize(n);
  return v;
}

std::vector<float> ReadFloats(hid_t file, const std::string& name, size_t n) {
  std::vector<float> v(std::max<size_t>(n, 1));
  EXPECT_GE(H5LTread_dataset_float(file, name.c_str(), v.data()), 0) << name;
  v.resize(n);
  return v;
}

TEST(HlocMatchFile, PairNamesFollowHlocsNamesToPair) {
  EXPECT_EQ(HlocPairName("a.jpg", "b.jpg"), "a.jpg/b.jpg");
  EXPECT_EQ(HlocPairName("seq/1.png", "seq/2.png"), "seq-1.png/seq-2.png");
}

TEST(HlocMatchFile, WritesOneIndexAndScorePerKeypointOfTheFirstImage) {
  testing::ScopedTempDir dir;
  const std::string path = dir.path() + "/matches.h5";
  {
    HlocMatchWriter w(path);
    // Unit descriptors at distance d have cosine similarity 1 - d^2 / 2.
    w.Add("a.png", "b.png", 5, {{1, 7, 0.5f}, {3, 0, 1.0f}});
    w.Add("sub/c.png", "a.png", 2, {});
    EXPECT_FALSE(fs::exists(path));  // nothing under the final name before Commit
    w.Commit();
  }
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  EXPECT_EQ(ReadInts(file, "a.png/b.png/matches0", 5), (std::vector<int>{-1, 7, -1, 0, -1}));
  const std::vector<float> s = ReadFloats(file, "a.png/b.png/matching_scores0", 5);
  EXPECT_FLOAT_EQ(s[1], 0.875f);
  EXPECT_FLOAT_EQ(s[3], 0.5f);
  EXPECT_EQ(s[0], 0.0f);
  EXPECT_EQ(ReadInts(file, "sub-c.png/a.png/matches0", 2), (std::vector<int>{-1, -1}));
  H5Fclose(file);
}

TEST(HlocMatchFile, BadInputIsAnErrorAndLeavesNoFile) {
  testing::ScopedTempDir dir;
  {
    HlocMatchWriter w(dir.path() + "/m.h5");
    w.Add("a.png", "b.png", 3, {{0, 1, 0.2f}});
    EXPECT_NE(testing::ErrorOf([&] { w.Add("a.png", "b.png", 3, {}); }).find("given twice"), std::string::npos);
    EXPECT_NE(testing::ErrorOf([&] { w.Add("a.png", "c.png", 3, {{3, 0, 0.1f}}); }).find("match of keypoint 3 of 3"),
              std::string::npos);
  }  // destroyed without Commit
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace geodesc
