// End-to-end runs on the real images of ../shared/data; skipped (with a
// message) in a clone without that folder.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "dataset/scene_dataset.h"
#include "support/test_images.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

int RunQuiet(const std::string& args) {
  std::string cmd = std::string(GEODESC_CLI_PATH) + " " + args + " > /dev/null 2>&1";
  int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

const std::string kData = GEODESC_SHARED_DATA;

TEST(RealData, PrepareBerlinScene) {
  const std::string images = kData + "/train/berlin/images";
  if (!fs::exists(images)) GTEST_SKIP() << images << " is missing (real data lives in ../shared/data)";
  std::string work = testing::MakeTempDir("prepare");
  ASSERT_EQ(RunQuiet("prepare --images " + images + " --work " + work + " --name berlin"), 0);
  SceneDataset scene = ReadSceneDataset(work + "/dataset");
  EXPECT_EQ(scene.images.size(), 3u);
  EXPECT_GT(scene.records.size(), 1000u);
  EXPECT_EQ(scene.pairs.size(), 3u);
  nlohmann::json summary = nlohmann::json::parse(ReadFileText(work + "/dataset/summary.json"));
  EXPECT_EQ(summary["registered_images"], 3);
  EXPECT_LT(summary["fraction_discarded"].get<double>(), 0.5);
  EXPECT_TRUE(fs::exists(work + "/dataset/match_sets.png"));
  EXPECT_TRUE(fs::exists(work + "/dataset/visibility.png"));
  // Resumable: a second run finds everything done.
  ASSERT_EQ(RunQuiet("prepare --images " + images + " --work " + work + " --name berlin"), 0);
  // From an existing sparse model (here the one just made): observations are
  // tied to our SIFT keypoints by position.
  ASSERT_EQ(RunQuiet("prepare --images " + images + " --work " + work + "/from_sparse --sparse " + work +
                     "/sparse/best --name berlin"),
            0);
  SceneDataset again = ReadSceneDataset(work + "/from_sparse/dataset");
  EXPECT_GT(again.records.size(), scene.records.size() / 2);
  EXPECT_EQ(RunQuiet("prepare --images " + images + " --work " + work + "/bad --sparse " + work + "/nothing"), 1);
  fs::remove_all(work);
}

TEST(RealData, MatchOxfordGraf) {
  const std::string dir = kData + "/eval/oxford/graf";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is missing (real data lives in ../shared/data)";
  std::string out = testing::MakeTempDir("graf");
  ASSERT_EQ(RunQuiet("match --descriptor sift --geometry homography --gt-homography " + dir + "/H1to3p.xml --json " +
                     out + "/m.json --viz " + out + "/m.png " + dir + "/img1.png " + dir + "/img3.png"),
            0);
  nlohmann::json j = nlohmann::json::parse(ReadFileText(out + "/m.json"));
  EXPECT_GT(j["correct"].get<int>(), 200);
  EXPECT_TRUE(fs::exists(out + "/m.png"));
  fs::remove_all(out);
}

}  // namespace
}  // namespace geodesc
