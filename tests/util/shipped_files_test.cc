#include "util/shipped_files.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace geodesc {
namespace {

namespace fs = std::filesystem;

// The installed share/geodesc/ comes first, then (in a build tree) the source
// tree; a file the project ships is found there, one it does not is "".
TEST(ShippedFiles, InstalledPackageFirstThenTheSourceTree) {
  const std::vector<std::string> c = ShippedFileCandidates("models/geodesc.gdm");
  ASSERT_FALSE(c.empty());
  EXPECT_NE(c.front().find("share/geodesc/models/geodesc.gdm"), std::string::npos);
#ifdef GEODESC_SOURCE_DIR
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.back(), (fs::path(GEODESC_SOURCE_DIR) / "models/geodesc.gdm").string());
  EXPECT_EQ(FindShippedFile("models/geodesc.gdm"), c.back());
  EXPECT_EQ(FindShippedFile("models/frames/affnet.pth"),
            (fs::path(GEODESC_SOURCE_DIR) / "models/frames/affnet.pth").string());
#endif
  EXPECT_EQ(FindShippedFile("models/no-such-file.gdm"), "");
  EXPECT_EQ(FindShippedFile("models"), "");  // a folder is not a file
}

}  // namespace
}  // namespace geodesc
