#include "evaluation/results_report.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/error_of.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

void Write(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
}

TEST(ResultsReport, TablesFromTaggedJsonAndTrainingRuns) {
  testing::ScopedTempDir dir;
  const std::string res = dir.path() + "/results";
  Write(res + "/c.json", R"({"benchmark": "compactness", "descriptor": "geodesc", "model": "0123456789abcdef",
        "quantized": true, "affine_shape": true, "descriptors": 123456, "images": 67, "threshold": 0.9,
        "compact_dim": 97})");
  Write(res + "/s.json", R"({"benchmark": "sfm", "method": "colmap-sift", "scene": "fountain-P11", "images": 11,
        "registered_images": 11, "sparse_points": 14796, "observations": 70348, "mean_track_length": 4.754,
        "mean_reprojection_error_px": 0.412, "camera_accuracy": {"median_position_error": 0.0073,
        "median_rotation_error_deg": 0.382}})");
  Write(res + "/p1.json", R"({"benchmark": "patches", "descriptor": "geodesc", "model": "fedcba9876543210",
        "model_name": "config4-geometric-e1", "model_steps": 1000, "match_sets": 256, "compact_dim": 23,
        "scenes": ["castle", "kitchen"], "metrics": {"fpr95": 0.0015,
        "fpr95_similar": 0.0, "average_precision": 0.9996, "fpr95_matchset": 0.0055, "matchset_accuracy": 0.97333,
        "positives": 4000, "negatives": 4000, "matchset_negatives": 1032192}})");
  Write(res + "/p2.json", R"({"benchmark": "patches", "descriptor": "sift", "scenes": ["castle", "kitchen"], "metrics": {"fpr95": 0.0053,
        "fpr95_similar": 0.0018, "average_precision": 0.9987, "fpr95_matchset": 0.0161, "matchset_accuracy": 0.9701}})");
  Write(res + "/s2.json", R"({"benchmark": "sfm", "method": "geodesc", "model": "models/other-model.gdm",
        "scene": "fountain-P11", "images": 11, "registered_images": 10, "sparse_points": 9000, "observations": 40000,
        "mean_track_length": 4.44, "mean_reprojection_error_px": 0.5})");
  Write(res + "/junk.json", "[1, 2]");
  Write(res + "/untagged.json", R"({"x": 1})");
  for (const char* name : {"a", "b"}) {
    const std::string run = dir.path() + "/runs/" + name;
    Write(run + "/config.json", std::string(R"({"name": "config-)") + name +
                                    R"(", "batch": "geometric", "loss": "geodesc", "use_e2": true, "lambda": 0.2})");
    // Run b has validated only at step 250: the table compares step 250 alone.
    Write(run + "/log.csv", std::string("step,loss,e1,e2,lr,patches_per_s,val_fpr95,val_accuracy\n") +
                                "1,0.5,0.5,0,0.001,900,,\n250,0.4,0.4,0,0.001,900,0.125,0.75\n" +
                                (name[0] == 'a' ? "500,0.3,0.3,0,0.001,900,0.1,0.8\n" : ""));
  }
  const std::vector<ReportedModel> models = {{"geodesc.gdm", "4b9eeef96d9b443d", "config5b", 1000, true},
                                             {"old.gdm", "ca7dc266246eb436", "config5", 1850, false}};
  ResultsReport r = BuildResultsReport({res, {dir.path() + "/runs/a", dir.path() + "/runs/b"}, models});
  EXPECT_NE(r.markdown.find("| `geodesc.gdm` | 4b9eeef9 | config5b | 1,000 | **the default model** |"), std::string::npos)
      << r.markdown;
  EXPECT_NE(r.markdown.find("| `old.gdm` | ca7dc266 | config5 | 1,850 |  |"), std::string::npos) << r.markdown;
  EXPECT_NE(r.markdown.find("| GeoDesc 01234567 uint8 affine | 123,456 | 67 | 0.90 | 97 | 100 |"), std::string::npos)
      << r.markdown;
  EXPECT_NE(r.markdown.find("| fountain-P11 | COLMAP SIFT | 11 | 11 | 14,796 | 70,348 | 4.75 | 0.41 | 0.0073 | 0.382 |"),
            std::string::npos)
      << r.markdown;
  EXPECT_NE(r.markdown.find("| paper GeoDesc |  | 11 | 16,687 |"), std::string::npos);
  EXPECT_NE(r.markdown.find("| paper DSP-SIFT |  | 11 | 14,785 | 71K | 4.80 | 0.41 |"), std::string::npos);
  EXPECT_NE(r.markdown.find("| config-a | geometric | E1 + 0.2 E2 | 75.00 |"), std::string::npos) << r.markdown;
  EXPECT_EQ(BuildResultsReport({res}).markdown.find("Models in the repository"), std::string::npos);
  EXPECT_NE(r.markdown.find("| GeoDesc fedcba98 (config4-geometric-e1) | 1,000 | 0.15 | 0.00 | 99.96 | 0.55 | 97.33 | 23 |"),
            std::string::npos)
      << r.markdown;
  EXPECT_NE(r.markdown.find("| SIFT |  | 0.53 |"), std::string::npos) << r.markdown;
  // The command names the scenes the results were measured on.
  EXPECT_NE(r.markdown.find("--data work/scenes/{castle,kitchen}/dataset"), std::string::npos) << r.markdown;
  EXPECT_EQ(r.markdown.find("step 500"), std::string::npos);
  EXPECT_NE(r.markdown.find("| GeoDesc other-model | 11 | 10 | 9,000 |"), std::string::npos) << r.markdown;
  // The side-by-side table: one row per descriptor and model, SIFT first; COLMAP's
  // pipeline and uint8 results stay in their sections.
  const size_t side = r.markdown.find("## Every descriptor on every benchmark");
  ASSERT_NE(side, std::string::npos) << r.markdown;
  const std::string table = r.markdown.substr(side, r.markdown.find("\n## ", side + 1) - side);
  const size_t sift = table.find("| SIFT |  |  |  |  |  |  |  | 97.0 |  |");
  const size_t config4 = table.find("| GeoDesc fedcba98 (config4-geometric-e1) |  |  |  |  |  |  |  | 97.3 |  |");
  EXPECT_NE(sift, std::string::npos) << table;
  EXPECT_NE(config4, std::string::npos) << table;
  EXPECT_LT(sift, config4);
  EXPECT_NE(table.find("| GeoDesc other-model |  |  |  |  |  | 9,000 (10/11) |  |  |  |"), std::string::npos) << table;
  EXPECT_EQ(table.find("COLMAP"), std::string::npos) << table;
  EXPECT_EQ(table.find("01234567"), std::string::npos) << table;  // the uint8 compactness result
  EXPECT_EQ(r.used.size(), 5u);
  EXPECT_EQ(r.skipped.size(), 2u);
}

// A whole hpatches JSON whose every figure is `v` (matching: `m`).
std::string HpatchesJson(double v, double m, const std::string& extra) {
  std::string levels;
  auto per_level = [&](const std::string& body) {
    std::string s;
    for (const char* l : {"e", "h", "t"}) s += std::string(s.empty() ? "" : ", ") + "\"" + l + "\": " + body;
    return "{" + s + "}";
  };
  const std::string x = std::to_string(v), mm = std::to_string(m);
  return R"({"benchmark": "hpatches", "descriptor": "sift", "data": "hp", )" + extra +
         R"("mean": {"verification": )" + x + R"(, "matching": )" + mm + R"(, "retrieval": )" + x + "}, " +
         R"("verification": )" + per_level(R"({"inter": {"ap": )" + x + R"(}, "intra": {"ap": )" + x + "}}") + ", " +
         R"("matching": )" + per_level(R"({"view": )" + mm + R"(, "illum": )" + mm + "}") + ", " +
         R"("retrieval": )" + per_level(R"({"mean": )" + x + "}") + "}";
}

// Results on an oriented set are compared with the upright ones in their own
// table and never stand in for them in the main tables.
TEST(ResultsReport, OrientedHpatchesSetsStandApart) {
  testing::ScopedTempDir dir;
  const std::string res = dir.path() + "/results";
  Write(res + "/hpatches-sift.json", HpatchesJson(0.5, 0.25, ""));
  Write(res + "/hpatches-oriented-sift.json", HpatchesJson(0.6, 0.30, R"("oriented": true, )"));
  ResultsReport r = BuildResultsReport({res});
  EXPECT_EQ(r.used.size(), 2u);
  const size_t side = r.markdown.find("## Every descriptor on every benchmark");
  ASSERT_NE(side, std::string::npos) << r.markdown;
  const std::string table = r.markdown.substr(side, r.markdown.find("\n## ", side + 1) - side);
  EXPECT_NE(table.find("| SIFT | 50.0 / 25.0 / 50.0 |"), std::string::npos) << table;
  EXPECT_EQ(table.find("60.0"), std::string::npos) << table;
  EXPECT_NE(r.markdown.find("| SIFT | hp | 50.0 | 25.0 | 50.0 |"), std::string::npos) << r.markdown;
  EXPECT_EQ(r.markdown.find("| SIFT | hp | 60.0 |"), std::string::npos) << r.markdown;
  EXPECT_NE(r.markdown.find("| SIFT | 50.0 / 25.0 / 50.0 | 60.0 / 30.0 / 60.0 | +5.0 |"), std::string::npos)
      << r.markdown;
}

// The paper's figures are of 128-d descriptors: a PCA-compacted row has none.
TEST(ResultsReport, CompactRowsHaveNoPublishedFigures) {
  testing::ScopedTempDir dir;
  const std::string res = dir.path() + "/results";
  auto geodesc = [](const std::string& extra) {
    std::string j = HpatchesJson(0.5, 0.25, R"("model": "0123456789abcdef", )" + extra);
    return j.replace(j.find("\"sift\""), 6, "\"geodesc\"");
  };
  Write(res + "/hpatches-geodesc.json", geodesc(""));
  Write(res + "/hpatches-geodesc-d64.json", geodesc(R"("dims": 64, )"));
  // Patches blurred to the model's training blur: a row of its own, labelled.
  Write(res + "/hpatches-geodesc-blurred.json", geodesc(R"("input_blur": 1.51, )"));
  ResultsReport r = BuildResultsReport({res});
  EXPECT_NE(r.markdown.find("| GeoDesc 01234567 (input blurred 1.51 px) | hp | 50.0 | 25.0 | 50.0 |"), std::string::npos)
      << r.markdown;
  EXPECT_NE(r.markdown.find("| GeoDesc 01234567 | hp | 50.0 | 25.0 | 50.0 | 91.1 / 59.1 / 74.9 |"), std::string::npos)
      << r.markdown;
  EXPECT_NE(r.markdown.find("| GeoDesc 01234567 64-d | hp | 50.0 | 25.0 | 50.0 |  |"), std::string::npos) << r.markdown;
}

TEST(ResultsReport, Errors) {
  testing::ScopedTempDir dir;
  EXPECT_NE(testing::ErrorOf([&] { BuildResultsReport({dir.path() + "/none"}); }).find("no such results folder"),
            std::string::npos);
  Write(dir.path() + "/r/x.json", R"({"benchmark": "compactness", "descriptor": "sift"})");
  EXPECT_NE(testing::ErrorOf([&] { BuildResultsReport({dir.path() + "/r"}); }).find("lacks a field"), std::string::npos);
  fs::remove(dir.path() + "/r/x.json");
  Write(dir.path() + "/run/config.json", "{}");
  Write(dir.path() + "/run/log.csv", "a,b\n");
  EXPECT_NE(testing::ErrorOf([&] { BuildResultsReport({dir.path() + "/r", {dir.path() + "/run"}}); })
                .find("not a geodesc training log"),
            std::string::npos);
}

}  // namespace
}  // namespace geodesc
