// The reconstruction study's table: rows in the rows file's order, the change
// against the row above, ratios to COLMAP SIFT, the spread of repeated mappings.
#include "evaluation/reconstruction_report.h"

#include <gtest/gtest.h>

#include <fstream>

#include "support/error_of.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

std::string SfmRecord(int points, int observations, const std::string& extra = "") {
  return R"({"benchmark": "sfm", "images": 11, "registered_images": 11, "keypoints": 90112, "matches": 1000,
             "verified_matches": 800, "sparse_points": )" +
         std::to_string(points) + R"(, "observations": )" + std::to_string(observations) +
         R"(, "mean_track_length": 4.5, "mean_reprojection_error_px": 0.41,
             "camera_accuracy": {"median_position_error": 0.0074, "median_rotation_error_deg": 0.381},
             "seconds": {"features": 10, "matching": 5, "mapping": 20})" +
         extra + "}";
}

TEST(ReconstructionReport, RowsChangesRatiosAndSpreads) {
  testing::ScopedTempDir tmp;
  const fs::path dir = fs::path(tmp.path()) / "docs" / "results" / "reconstruction";
  WriteText(dir / "rows.txt",
        "# comment\ncolmap colmap --colmap-sift\npaper sift,geodesc\nunrun sift --contrast-threshold 0.02\n"
        "ratio sift,geodesc --ratio 0.8\n"
        "guided geodesc --ratio 0.8 --guided --mapping-runs 2\nmissing geodesc --refine\n"
        "side-a geodesc --ratio 0.8 --guided --keep-by response\nside-b geodesc --ratio 0.8 --guided --refine\n");
  WriteText(dir / "fountain" / "colmap-colmap.json", SfmRecord(10000, 50000));
  WriteText(dir / "fountain" / "paper-sift.json", SfmRecord(8000, 40000));
  WriteText(dir / "fountain" / "ratio-geodesc.json", SfmRecord(12000, 60000));
  WriteText(dir / "fountain" / "guided-geodesc.json",
        SfmRecord(15000, 75000,
               R"(, "mapping_runs": [{"sparse_points": 15000, "observations": 75000, "mean_track_length": 4.5,
                   "mean_reprojection_error_px": 0.4}, {"sparse_points": 14000, "observations": 70000,
                   "mean_track_length": 4.4, "mean_reprojection_error_px": 0.5}])"));
  WriteText(dir / "fountain" / "side-a-geodesc.json", SfmRecord(15000, 75000));
  WriteText(dir / "fountain" / "side-b-geodesc.json", SfmRecord(15000, 75000));
  WriteText(dir / "fountain" / "colmap-colmap.png", "png");
  // eval consistency's record of one row (the others show "-").
  WriteText(dir / "fountain" / "consistency" / "ratio-geodesc.json",
            R"({"tracks": {"points_above_px": {"1": 0.3, "4": 0.041}},
                "verified_matches": {"fraction_above_px": {"4": 0.104}}})");
  const std::string md = ReconstructionReport(dir.string());
  EXPECT_NE(md.find("### fountain"), std::string::npos);
  // Pictures are linked from two folders up (docs/, for docs/results/reconstruction).
  EXPECT_NE(md.find("![fountain colmap-colmap](results/reconstruction/fountain/colmap-colmap.png)"),
            std::string::npos)
      << md;
  // Ratios to COLMAP's default row, change against the row above, descriptor names.
  EXPECT_NE(md.find("| `ratio` | `--ratio 0.8` | GeoDesc | 90,112 | 1,000 / 800 | 11/11 | 12,000 (1.20x) | "
                    "60,000 (1.20x) | 4.50 | 0.41 | 0.0074 | 0.381 | 10.4 / 4.1 | 35 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| `guided` | `--guided` | GeoDesc |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `paper` |  | SIFT |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.0074 | 0.381 | - | 35 |"), std::string::npos) << md;
  // A side row reads against the closest row above, named when it is not the row just above.
  EXPECT_NE(md.find("| `side-a` | `--keep-by response` | GeoDesc |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `side-b` | against `guided`: `--refine` | GeoDesc |"), std::string::npos) << md;
  // A row without a record is left out; the rows list names it.
  EXPECT_EQ(md.find("| `missing` |"), std::string::npos);
  EXPECT_NE(md.find("- `missing` (GeoDesc): `--refine`"), std::string::npos);
  // Order: the rows file's, not the file names'.
  EXPECT_LT(md.find("| `paper` |"), md.find("| `ratio` |"));
  EXPECT_LT(md.find("| `ratio` |"), md.find("| `guided` |"));
  // The spread of the repeated mappings: mean (min - max).
  EXPECT_NE(md.find("| `guided` | GeoDesc | 2 | mapping only | 14,500 (14,000 - 15,000) | 72,500 (70,000 - 75,000) |"),
            std::string::npos)
      << md;
}

TEST(ReconstructionReport, ClearErrors) {
  testing::ScopedTempDir tmp;
  const fs::path dir(tmp.path());
  EXPECT_NE(testing::ErrorOf([&] { ReconstructionReport(dir.string()); }).find("no rows file"), std::string::npos);
  WriteText(dir / "rows.txt", "lonely\n");
  EXPECT_NE(testing::ErrorOf([&] { ReconstructionReport(dir.string()); }).find("needs a name and its descriptors"),
            std::string::npos);
  WriteText(dir / "rows.txt", "paper sift\n");
  WriteText(dir / "s" / "paper-sift.json", "[1, 2]");
  EXPECT_NE(testing::ErrorOf([&] { ReconstructionReport(dir.string()); }).find("not a JSON object"),
            std::string::npos);
}

}  // namespace
}  // namespace geodesc
