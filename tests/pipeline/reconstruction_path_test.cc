// The reconstruction path's pieces on a rendered scene: guided matching adds
// matches, the COLMAP options reach COLMAP, and the refinement
// (point_triangulator + bundle_adjuster) writes a model beside the mapper's.
#include <gtest/gtest.h>

#include <filesystem>

#include "colmap/colmap_runner.h"
#include "colmap/reconstruct.h"
#include "pipeline/colmap_export.h"
#include "pipeline/reconstruction_path.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "support/synthetic_scene.h"
#include "util/error.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

TEST(ReconstructionOptions, ParsesAndChecksColmapOptions) {
  EXPECT_EQ(colmap::ParseColmapOption("Mapper.tri_min_angle=1.5"),
            std::make_pair(std::string("Mapper.tri_min_angle"), std::string("1.5")));
  for (const char* bad : {"Mapper.tri_min_angle", "=1", "Mapper.x=", "tri_min_angle=1", "Mapper.x y=1"})
    EXPECT_THROW(colmap::ParseColmapOption(bad), Error) << bad;
  colmap::ReconstructionOptions o;
  o.mapper = {{"SiftMatching.max_error", "4"}};  // in the wrong list
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("expected a Mapper.* option"), std::string::npos);
  o = colmap::ReconstructionOptions{};
  o.verification = {{"SiftMatching.max_error", "4 2"}};
  EXPECT_THROW(o.Check(), Error);
  EXPECT_EQ(colmap::ColmapArgs({{"Mapper.a", "1"}}), (std::vector<std::string>{"--Mapper.a", "1"}));
}

// The defaults verify at 2 px (the camera-accuracy rule's choice); a user's
// option of the same name replaces a default, others are added after it, and
// the paper's protocol keeps COLMAP's own verification.
TEST(ReconstructionOptions, UserOptionsOverrideTheDefaultsByName) {
  const colmap::ColmapOptionList defaults = ReconstructionPathDefaults().reconstruction.verification;
  EXPECT_EQ(defaults, (colmap::ColmapOptionList{{"SiftMatching.max_error", "2"}}));
  EXPECT_TRUE(PaperProtocol().reconstruction.verification.empty());
  EXPECT_EQ(colmap::MergedColmapOptions(defaults, {{"SiftMatching.max_error", "4"}}),
            (colmap::ColmapOptionList{{"SiftMatching.max_error", "4"}}));
  EXPECT_EQ(colmap::MergedColmapOptions(defaults, {{"SiftMatching.min_num_inliers", "30"}}),
            (colmap::ColmapOptionList{{"SiftMatching.max_error", "2"}, {"SiftMatching.min_num_inliers", "30"}}));
  EXPECT_EQ(colmap::MergedColmapOptions(defaults, {}), defaults);
}

TEST(ReconstructionPath, GuidedMatchingAndRefinementOnARenderedScene) {
  if (colmap::FindColmapOrEmpty().empty()) GTEST_SKIP() << "colmap not on PATH: reconstruction path test skipped";
  testing::ScopedTempDir dir;
  testing::SyntheticSceneOptions scene;
  scene.num_views = 5;
  testing::WriteSceneImages(testing::RenderRoomCorner(scene), dir / "images");
  ColmapExportOptions o;
  o.extraction.kind = DescriptorKind::kSift;
  o.extraction.detector.max_keypoints = 1500;
  o.matching.ratio = 0.8f;
  const ColmapExportResult plain = ExportToColmap(dir / "plain.db", dir / "images", o);
  o.verification.guided = true;
  const ColmapExportResult guided = ExportToColmap(dir / "guided.db", dir / "images", o);
  std::printf("[ matches  ] plain %zu, guided %zu\n", plain.matches, guided.matches);
  EXPECT_GT(guided.matches, plain.matches + plain.matches / 20);

  colmap::ReconstructionOptions r;
  r.mapper = {{"Mapper.tri_min_angle", "1"}};
  r.refine = true;
  colmap::ReconstructionTimings t;
  const colmap::LargestModel refined = colmap::ReconstructFromDatabase(
      dir / "guided.db", guided.pairs_path, dir / "images", dir / "sparse", r, &t);
  EXPECT_EQ(fs::path(refined.dir), fs::path(dir / "sparse") / "refined");
  EXPECT_GT(t.refinement, 0);
  EXPECT_EQ(refined.statistics.num_registered_images, 5u);
  const std::vector<std::string> mapped = colmap::ListSubModels(dir / "sparse");
  ASSERT_FALSE(mapped.empty());  // "refined" is not a sub-model name
  const colmap::LargestModel before = colmap::FindLargestModel(mapped);
  std::printf("[ model    ] mapper %zu points / %zu observations, refined %zu / %zu\n",
              before.statistics.num_points3D, before.statistics.num_observations,
              refined.statistics.num_points3D, refined.statistics.num_observations);
  EXPECT_GE(refined.statistics.num_observations, before.statistics.num_observations);
  EXPECT_LT(refined.statistics.mean_reprojection_error, 1.0);

  // The options reach COLMAP: one it does not know fails the mapper, naming its log.
  r.mapper = {{"Mapper.no_such_option", "1"}};
  r.refine = false;
  const std::string error = testing::ErrorOf([&] {
    colmap::ReconstructFromDatabase(dir / "guided.db", "", dir / "images", dir / "sparse2", r);
  });
  EXPECT_NE(error.find("mapper.log"), std::string::npos) << error;
}

}  // namespace
}  // namespace geodesc
