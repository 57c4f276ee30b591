// `geodesc reconstruct` on a folder as users have them: two unrelated subjects
// of 3 photos each and two distractors, one photo of each of two other scenes.
// The pair gate must keep every cross-subject pair out of the database, the
// mapper must give each subject its own model (COLMAP alone discards models of
// fewer than min(N, 10) images), and the distractors stay unregistered.
// Without the gate (--no-pair-gate --no-guided) COLMAP's verification accepts
// every one of the 22 cross pairs of these images with 17-21 inliers, and the
// mapper fails: the test fails without the gate. Also a
// folder where nothing can be mapped, and one of a single photo.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "colmap/colmap_runner.h"
#include "colmap/database.h"
#include "pipeline/reconstruction_path.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "support/synthetic_scene.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

// Views `first`..`first + count - 1` of a room corner papered with texture `seed`, as <prefix>_NN.png.
void WriteSubject(const std::string& dir, const std::string& prefix, uint32_t seed, int count, int first = 0) {
  testing::SyntheticSceneOptions o;
  o.num_views = first + count;
  o.arc_degrees = 12.0 * (first + count - 1);
  o.seed = seed;
  const testing::SyntheticScene scene = testing::RenderRoomCorner(o);
  testing::SyntheticScene kept = scene;
  kept.views.clear();
  for (int v = first; v < first + count; ++v) {
    kept.views.push_back(scene.views[v]);
    kept.views.back().name = prefix + "_" + std::to_string(v) + ".png";
  }
  testing::WriteSceneImages(kept, dir);
}

std::string Subject(const std::string& name) { return name.substr(0, name.find('_')); }

ReconstructionPathOptions Defaults() {
  ReconstructionPathOptions o = ReconstructionPathDefaults();
  o.export_options.matching.ratio = DefaultMatchingRatio(o.export_options.extraction);
  return o;
}

TEST(MessyFolder, TwoSubjectsAndDistractorsGiveOneModelPerSubject) {
  if (colmap::FindColmapOrEmpty().empty()) GTEST_SKIP() << "colmap not on PATH: messy-folder test skipped";
  testing::ScopedTempDir dir;
  const std::string images = dir / "photos";
  WriteSubject(images, "castle", 7, 3);
  WriteSubject(images, "kermit", 1234, 3);
  WriteSubject(images, "other", 99, 1);
  WriteSubject(images, "stray", 4321, 1, 2);
  const ReconstructionPathResult r = RunReconstructionPath(images, dir / "out", Defaults());
  for (const std::string& line : DescribeReconstructionPath(r)) std::printf("[ summary  ] %s\n", line.c_str());
  ASSERT_TRUE(r.ok()) << r.failure;

  // No verified pair joins two subjects, or a distractor to anything.
  colmap::Database db = colmap::Database::Open(r.database, true);
  std::map<uint32_t, std::string> names;
  for (const colmap::DatabaseImage& image : db.ReadImages()) names[image.image_id] = image.name;
  size_t within = 0;
  for (const colmap::ImagePairInfo& p : db.ListTwoViewGeometries()) {
    if (p.num_matches == 0) continue;
    const std::string a = names[p.image_id1], b = names[p.image_id2];
    EXPECT_EQ(Subject(a), Subject(b)) << a << " - " << b << ": " << p.num_matches << " verified matches";
    within += Subject(a) == Subject(b);
  }
  EXPECT_EQ(within, 6u);  // each subject's 3 pairs
  EXPECT_GE(r.features.pairs_gated_out, 1u);

  // One model per subject, each complete; the distractors in none.
  EXPECT_EQ(r.timings.min_model_size, 3);
  ASSERT_EQ(r.models.size(), 2u);
  std::set<std::string> subjects;
  for (const ReconstructedModel& m : r.models) {
    ASSERT_EQ(m.images.size(), 3u) << m.dir;
    for (const std::string& name : m.images) EXPECT_EQ(Subject(name), Subject(m.images.front())) << name;
    subjects.insert(Subject(m.images.front()));
  }
  EXPECT_EQ(subjects, (std::set<std::string>{"castle", "kermit"}));
  EXPECT_EQ(r.unregistered, (std::vector<std::string>{"other_0.png", "stray_2.png"}));
  EXPECT_EQ(r.graph.isolated, r.unregistered);
  EXPECT_TRUE(fs::exists(dir / "out/model.png"));
}

TEST(MessyFolder, NothingToMapGivesASummaryNotAnException) {
  if (colmap::FindColmapOrEmpty().empty()) GTEST_SKIP() << "colmap not on PATH: messy-folder test skipped";
  testing::ScopedTempDir dir;
  const std::string images = dir / "photos";
  WriteSubject(images, "other", 99, 1);
  WriteSubject(images, "stray", 4321, 1);
  WriteSubject(images, "third", 555, 1);
  const ReconstructionPathResult r = RunReconstructionPath(images, dir / "out", Defaults());
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.models.empty());
  EXPECT_EQ(r.unregistered.size(), 3u);
  std::string summary;
  for (const std::string& line : DescribeReconstructionPath(r)) summary += line + "\n";
  EXPECT_NE(summary.find("no model: no pair of images has verified matches"), std::string::npos) << summary;
  EXPECT_NE(summary.find("no verified partner (3"), std::string::npos) << summary;
  EXPECT_NE(summary.find("what to try"), std::string::npos) << summary;
  EXPECT_FALSE(fs::exists(dir / "out/model.png"));
}

TEST(MessyFolder, OnePhotoIsAOneLineError) {
  testing::ScopedTempDir dir;
  WriteSubject(dir / "photos", "castle", 7, 1);
  const std::string error = testing::ErrorOf([&] { RunReconstructionPath(dir / "photos", dir / "out", Defaults()); });
  EXPECT_NE(error.find("need at least 2 images (found 1)"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace geodesc
