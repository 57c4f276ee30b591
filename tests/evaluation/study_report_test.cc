// The training study's table: changes measured against the reference row,
// the data label, missing benchmarks shown as "-", clear errors.
#include "evaluation/study_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <tuple>
#include <vector>

#include "support/error_of.h"
#include "support/scoped_temp_dir.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

void Write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

void WriteRow(const fs::path& dir, const std::string& config, double matching) {
  Write(dir / "config.json", config);
  Write(dir / "data.txt", "/w/scenes/a/dataset\n/w/scenes/b/dataset\n");
  Write(dir / "hpatches.json",
        R"({"benchmark": "hpatches", "mean": {"verification": 0.8, "matching": )" + std::to_string(matching) +
            R"(, "retrieval": 0.55}})");
  Write(dir / "homography.json", R"({"overall": {"matching_score": 0.21, "recall": 0.5}})");
  Write(dir / "graf1-3.json", R"({"correct": 812})");
}

TEST(StudyReport, RowsAgainstTheReference) {
  testing::ScopedTempDir tmp;
  const fs::path dir(tmp.path());
  WriteRow(dir / "reference", R"({"name": "ref", "optimizer": "adam", "steps": 3000, "lr": 0.001})", 0.30);
  // A float as configs store it (single precision, 0.15 as a double).
  WriteRow(dir / "adamw", R"({"name": "x", "optimizer": "adamw", "steps": 3000, "lr": 0.001,
           "jitter_shift": 0.15000000596046448})", 0.335);
  Write(dir / "adamw" / "patches.json", R"({"metrics": {"matchset_accuracy": 0.97}})");
  Write(dir / "k12" / "config.json", R"({"name": "ref", "optimizer": "adam", "steps": 3000, "lr": 0.001})");
  Write(dir / "k12" / "data.txt", "/w/scenes-k12/a/dataset\n");
  Write(dir / "not-a-row" / "notes.txt", "ignored: no config.json");

  std::vector<StudyRow> rows = ReadStudy(dir.string());
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].name, "reference");  // first, whatever its name sorts as
  EXPECT_EQ(rows[0].changes, "");
  EXPECT_EQ(rows[1].name, "adamw");
  EXPECT_EQ(rows[1].changes, "jitter_shift: 0.15; optimizer: adamw");  // the name is not a change
  EXPECT_DOUBLE_EQ(rows[1].matching, 0.335);
  EXPECT_DOUBLE_EQ(rows[1].top1, 0.97);
  EXPECT_TRUE(std::isnan(rows[0].top1));
  EXPECT_EQ(rows[2].data, "1 scenes, scenes-k12");
  EXPECT_TRUE(std::isnan(rows[2].matching));

  Write(dir / "adamw" / "hpatches-blurred.json", R"({"mean": {"verification": 0.9, "matching": 0.45, "retrieval": 0.8}})");
  Write(dir / "reference" / "hpatches-blurred.json", R"({"mean": {"verification": 0.9, "matching": 0.4, "retrieval": 0.8}})");
  Write(dir / "CONCLUSION.md", "The conclusion.\n");
  const std::string md = StudyReport(dir.string());
  EXPECT_NE(md.find("| adamw | `reference` | jitter_shift: 0.15; optimizer: adamw | 2 scenes | 3000 | "
                    "80.0 / 33.5 (+3.5) / 55.0 | 21.0 / 50.0 | 812 | 97.0 | 90.0 / 45.0 (+5.0) / 80.0 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| k12 | `reference` | (none) | 1 scenes, scenes-k12 | 3000 | - / - / - | - / - | - | - | - / - / - |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("The conclusion."), std::string::npos);
}

// Rows follow the rows file. Each is read against the closest scored row above
// it, on the same preparation of the scenes where there is one: a 1-scene row
// shares its preparation, and a combination is read against its nearest part.
// Three configurations: the reference, one change (optimizer), two changes.
const std::string ref = R"({"name": "ref", "optimizer": "adam", "jitter": 0, "steps": 3000})";
const std::string adamw = R"({"name": "a", "optimizer": "adamw", "jitter": 0, "steps": 3000})";
const std::string both = R"({"name": "b", "optimizer": "adamw", "jitter": 2, "steps": 3000})";

TEST(StudyReport, OrderPreparationsAndBaselines) {
  testing::ScopedTempDir tmp;
  const fs::path dir(tmp.path());
  const std::string first = R"({"a": {"patches": 10}, "b": {"patches": 20}})";
  const std::string second = R"({"a": {"patches": 11}, "b": {"patches": 20}})";
  for (const auto& [row, config, scenes, matching] :
       std::vector<std::tuple<std::string, std::string, std::string, double>>{
           {"reference", ref, first, 0.30},
           {"zeta", adamw, first, 0.32},
           {"reference-rerun", ref, second, 0.28},
           {"alpha", adamw, second, 0.35},
           {"both", both, second, 0.36},
           {"one-scene", both, R"({"a": {"patches": 11}})", 0.29},
           {"unprepared", both, "", 0.31}}) {
    WriteRow(dir / row, config, matching);
    if (!scenes.empty()) Write(dir / row / "scenes.json", scenes);
  }
  Write(dir / "one-scene" / "data.txt", "/w/scenes/a/dataset\n");
  Write(dir / "rows.txt", "# comment\nreference all\nzeta all x=1\nreference-rerun all\n\nalpha all\nboth all\n");
  const std::vector<StudyRow> rows = ReadStudy(dir.string());
  std::vector<std::string> names, baselines;
  std::vector<int> preparations;
  for (const StudyRow& r : rows) {
    names.push_back(r.name);
    baselines.push_back(r.baseline);
    preparations.push_back(r.preparation);
  }
  // Rows not in the file follow by name.
  EXPECT_EQ(names, (std::vector<std::string>{"reference", "zeta", "reference-rerun", "alpha", "both", "one-scene",
                                             "unprepared"}));
  EXPECT_EQ(preparations, (std::vector<int>{1, 1, 2, 2, 2, 2, 0}));
  // reference-rerun: no row of its preparation above, so the closest of all
  // (reference, unchanged); "both" is one change from alpha; one-scene
  // differs from "both" only in its data; unprepared is read among all rows.
  EXPECT_EQ(baselines, (std::vector<std::string>{"", "reference", "reference", "reference-rerun", "alpha", "both",
                                                 "both"}));
  EXPECT_EQ(rows[4].changes, "jitter: 2");
  EXPECT_EQ(rows[5].changes, "");
  const std::string md = StudyReport(dir.string());
  EXPECT_NE(md.find("| reference |  | (none) | 2 scenes, preparation 1 | 3000 | 80.0 / 30.0 / 55.0 |"),
            std::string::npos)
      << md;
  // The second reference against the first: the spread between preparations.
  EXPECT_NE(md.find("| reference-rerun | `reference` | (none) | 2 scenes, preparation 2 | 3000 | "
                    "80.0 / 28.0 (-2.0) / 55.0 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| alpha | `reference-rerun` | optimizer: adamw | 2 scenes, preparation 2 | 3000 | "
                    "80.0 / 35.0 (+7.0) / 55.0 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| one-scene | `both` | (none) | 1 scenes, preparation 2 | 3000 | 80.0 / 29.0 (-7.0) / 55.0 |"),
            std::string::npos)
      << md;
}

// A row that names its comparator in rows.txt (against=ROW) is read against
// it, also across preparations; one whose named row has no record yet falls
// back to the closest row above.
TEST(StudyReport, ExplicitComparator) {
  testing::ScopedTempDir tmp;
  const fs::path dir(tmp.path());
  for (const auto& [row, config, matching] : std::vector<std::tuple<std::string, std::string, double>>{
           {"reference", ref, 0.30}, {"alpha", adamw, 0.35}, {"both", both, 0.36}, {"later", both, 0.37}}) {
    WriteRow(dir / row, config, matching);
  }
  Write(dir / "rows.txt",
        "reference all\nalpha all optimizer=adamw\nboth all jitter=2 optimizer=adamw against=reference\n"
        "later all jitter=2 optimizer=adamw against=not-run-yet\n");
  const std::vector<StudyRow> rows = ReadStudy(dir.string());
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[1].baseline, "reference");
  EXPECT_EQ(rows[2].baseline, "reference");  // named, though alpha is one change closer
  EXPECT_EQ(rows[2].changes, "jitter: 2; optimizer: adamw");
  EXPECT_EQ(rows[3].baseline, "both");  // the named row has no record: the closest above
  EXPECT_NE(StudyReport(dir.string()).find("| both | `reference` | jitter: 2; optimizer: adamw | 2 scenes | 3000 | "
                                           "80.0 / 36.0 (+6.0) / 55.0 |"),
            std::string::npos);
}

// A key the trainer began to write later: an older record lacks it, and the
// trainer's default stands for it, so only a value away from the default is a change.
TEST(StudyReport, KeysAnOlderRecordLacks) {
  testing::ScopedTempDir tmp;
  const fs::path dir(tmp.path());
  WriteRow(dir / "reference", R"({"name": "ref", "steps": 3000})", 0.30);
  WriteRow(dir / "same", R"({"name": "s", "steps": 3000, "lr_linear_from": -1})", 0.31);
  WriteRow(dir / "moved", R"({"name": "m", "steps": 3000, "lr_linear_from": 1000})", 0.32);
  Write(dir / "rows.txt", "reference all\nsame all\nmoved all\n");
  const nlohmann::json defaults = {{"lr_linear_from", -1}, {"steps", 20000}};
  std::vector<StudyRow> rows = ReadStudy(dir.string(), defaults);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].changes, "");
  EXPECT_EQ(rows[2].baseline, "reference");  // one change from either: ties go to the higher row
  EXPECT_EQ(rows[2].changes, "lr_linear_from: 1000");
  // Without the defaults the new key reads as a change.
  rows = ReadStudy(dir.string());
  EXPECT_EQ(rows[1].changes, "lr_linear_from: -1");
  // A key the newer record lacks: the default stands for it there too.
  WriteRow(dir / "reference", R"({"name": "ref", "steps": 3000, "lr_linear_from": 1000})", 0.30);
  rows = ReadStudy(dir.string(), defaults);
  EXPECT_EQ(rows[1].changes, "lr_linear_from: -1");
}

TEST(StudyReport, Errors) {
  testing::ScopedTempDir tmp;
  const fs::path dir(tmp.path());
  EXPECT_NE(testing::ErrorOf([&] { ReadStudy((dir / "none").string()); }).find("no such study folder"),
            std::string::npos);
  Write(dir / "adamw" / "config.json", "{}");
  EXPECT_NE(testing::ErrorOf([&] { ReadStudy(dir.string()); }).find("no reference row"), std::string::npos);
  Write(dir / "reference" / "config.json", "{}");
  Write(dir / "reference" / "hpatches.json", "not json");
  EXPECT_NE(testing::ErrorOf([&] { ReadStudy(dir.string()); }).find("not a JSON object"), std::string::npos);
}

}  // namespace
}  // namespace geodesc
