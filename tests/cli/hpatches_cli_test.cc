// geodesc eval hpatches-make + eval hpatches end to end on a small generated sequence.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/run_cli.h"
#include "support/scoped_temp_dir.h"
#include "support/test_images.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

std::pair<int, std::string> RunGeodesc(const std::string& args) {
  testing::RunResult r = testing::RunCli(args);
  return {r.code, r.output};
}

// Runs `eval hpatches` with these flags and reads the JSON it writes to `json`.
nlohmann::json EvaluateToJson(const std::string& flags, const std::string& json) {
  auto [code, out] = RunGeodesc("eval hpatches " + flags + " --json " + json);
  EXPECT_EQ(code, 0) << out;
  std::ifstream in(json);
  return nlohmann::json::parse(in);
}

// `eval hpatches` with these flags fails, saying `message`.
void ExpectRefused(const std::string& flags, const std::string& message) {
  auto [code, out] = RunGeodesc("eval hpatches " + flags);
  EXPECT_EQ(code, 1) << flags;
  EXPECT_NE(out.find(message), std::string::npos) << out;
}

void WriteSequence(const std::string& dir, uint64_t seed) { testing::WriteHomographySequence(dir, 320, 240, seed); }

void ExpectFractions(const nlohmann::json& j, const std::string& where) {
  if (j.is_object() || j.is_array()) {
    for (auto& [k, v] : j.items()) ExpectFractions(v, where + "/" + k);
  } else if (j.is_number_float()) {
    EXPECT_GE(j.get<double>(), 0.0) << where;
    EXPECT_LE(j.get<double>(), 1.0) << where;
  }
}

TEST(HPatchesCli, MakeThenEvaluateSift) {
  testing::ScopedTempDir dir;
  WriteSequence(dir / "seqs/boat", 11);
  WriteSequence(dir / "seqs/leuven", 12);
  auto [code, out] = RunGeodesc("eval hpatches-make --sequences " + dir / "seqs" + " --out " + dir / "hp" + " --max-patches 60");
  ASSERT_EQ(code, 0) << out;
  EXPECT_TRUE(fs::exists(dir / "hp/v_boat/t5.png"));
  EXPECT_TRUE(fs::exists(dir / "hp/i_leuven/ref.png"));
  const std::string small = " --verification-pairs 5000 --queries 50 --distractors 200";
  std::tie(code, out) = RunGeodesc("eval hpatches --data " + dir / "hp" + " --descriptor sift --json " + dir / "r.json" +
                            " --plots " + dir / "plots" + " --descriptors-out " + dir / "csv" + small);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("mAP  verification"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir / "plots/hpatches-sift.png"));
  EXPECT_TRUE(fs::exists(dir / "csv/sift/v_boat/e1.csv"));
  std::ifstream in(dir / "r.json");
  nlohmann::json r = nlohmann::json::parse(in);
  for (const char* task : {"verification", "matching", "retrieval"}) ASSERT_TRUE(r["mean"].contains(task)) << task;
  for (const char* l : {"e", "h", "t"}) {
    ASSERT_TRUE(r["verification"][l]["inter"].contains("ap"));
    ASSERT_TRUE(r["verification"][l]["intra"].contains("ap"));
    ASSERT_TRUE(r["matching"][l].contains("view"));
    ASSERT_TRUE(r["matching"][l].contains("illum"));
    ASSERT_TRUE(r["retrieval"][l].contains("100"));
  }
  ExpectFractions(r["verification"], "verification");
  ExpectFractions(r["matching"], "matching");
  ExpectFractions(r["retrieval"], "retrieval");
  ExpectFractions(r["mean"], "mean");
  // SIFT on mildly jittered patches of a textured image matches far above chance.
  EXPECT_GT(r["mean"]["matching"].get<double>(), 0.2);

  // The CSVs evaluate to the same figures.
  std::tie(code, out) = RunGeodesc("eval hpatches --data " + dir / "hp" + " --descriptor sift --descriptors-in " + dir / "csv" +
                            " --json " + dir / "r2.json" + small);
  ASSERT_EQ(code, 0) << out;
  std::ifstream in2(dir / "r2.json");
  nlohmann::json r2 = nlohmann::json::parse(in2);
  for (const char* task : {"verification", "matching", "retrieval"})
    EXPECT_NEAR(r2["mean"][task].get<double>(), r["mean"][task].get<double>(), 1e-4) << task;

  // GeoDesc with the patches blurred to its training blur: recorded in the JSON and the name.
  const std::string hp = "--data " + dir / "hp" + small;
  const nlohmann::json b = EvaluateToJson(hp + " --input-blur --plots " + dir / "plots", dir / "b.json");
  EXPECT_NEAR(b["input_blur"].get<double>(), 32.0 / 21.21, 0.01);  // the shipped model: k = 21.2, level blur 1
  EXPECT_EQ(b["name"], "geodesc-blurred");
  EXPECT_TRUE(fs::exists(dir / "plots/hpatches-geodesc-blurred.png"));
  // The blur is GeoDesc's default; --no-input-blur feeds the patches as cut.
  const nlohmann::json d = EvaluateToJson(hp, dir / "d.json");
  EXPECT_EQ(d["name"], "geodesc-blurred");
  EXPECT_EQ(d["input_blur"], b["input_blur"]);
  // The same run twice: equal to the last bits of a double (the mean's summation order may differ).
  for (const char* task : {"matching", "retrieval", "verification"})
    EXPECT_NEAR(d["mean"][task].get<double>(), b["mean"][task].get<double>(), 1e-12) << task;
  const nlohmann::json n = EvaluateToJson(hp + " --no-input-blur", dir / "n.json");
  EXPECT_EQ(n["name"], "geodesc");
  EXPECT_EQ(n["input_blur"].get<double>(), 0.0);
  EXPECT_NE(n["mean"]["matching"].get<double>(), b["mean"]["matching"].get<double>());
  ExpectRefused("--data " + dir / "hp" + " --input-blur --no-input-blur", "--no-input-blur excludes");
  // The control: any descriptor with a blur given in pixels; SIFT on blurred patches differs from SIFT.
  const nlohmann::json s = EvaluateToJson(hp + " --descriptor sift --input-blur-px 1.5", dir / "s.json");
  EXPECT_EQ(s["name"], "sift-blur1.5");
  EXPECT_DOUBLE_EQ(s["input_blur"].get<double>(), 1.5);
  EXPECT_NE(s["mean"]["matching"].get<double>(), r["mean"]["matching"].get<double>());
  ExpectRefused("--data " + dir / "hp" + " --input-blur --input-blur-px 1", "exclude each other");
  ExpectRefused("--data " + dir / "hp" + " --descriptor sift --input-blur", "--input-blur applies to --descriptor geodesc");

  std::tie(code, out) = RunGeodesc("eval hpatches --data " + dir / "missing" + " --descriptor sift");
  EXPECT_EQ(code, 1);
  EXPECT_NE(out.find("no such directory"), std::string::npos) << out;
}

}  // namespace
}  // namespace geodesc
