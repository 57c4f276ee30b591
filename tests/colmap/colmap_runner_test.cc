#include "colmap/colmap_runner.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>

#include "colmap/database.h"
#include "colmap/subprocess.h"
#include "support/scoped_temp_dir.h"
#include "util/atomic_file.h"
#include "support/error_of.h"
#include "util/error.h"

namespace geodesc::colmap {
namespace {

namespace fs = std::filesystem;
using testing::ScopedTempDir;

using testing::ErrorOf;

// A stand-in for colmap: a shell script with the given body.
std::string FakeColmap(const ScopedTempDir& dir, const std::string& body) {
  const std::string path = dir / "colmap";
  WriteFileAtomic(path, "#!/bin/sh\n" + body + "\n");
  ::chmod(path.c_str(), 0755);
  return path;
}

TEST(Subprocess, FindsExecutables) {
  EXPECT_FALSE(FindExecutable("sh").empty());
  EXPECT_EQ(FindExecutable("sh").back(), 'h');
  EXPECT_TRUE(FindExecutable("no-such-program-geodesc").empty());
  EXPECT_TRUE(FindExecutable("/etc/passwd").empty());  // not executable
}

TEST(Subprocess, CapturesOutputExitCodeAndEnvironment) {
  ScopedTempDir dir;
  ProcessOptions options;
  options.environment = {{"GEODESC_TEST_VALUE", "it's here"}};
  const ProcessStatus status =
      RunProcess({FindExecutable("sh"), "-c", "echo out; echo \"$GEODESC_TEST_VALUE\" >&2; exit 3",
                  "arg with space"},
                 dir / "log.txt", options);
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.exit_code, 3);
  EXPECT_EQ(status.Describe(), "exit code 3");
  const std::string log = ReadFileText(dir / "log.txt");
  EXPECT_NE(log.find("'arg with space'"), std::string::npos) << log;  // the command line
  EXPECT_NE(log.find("\nout\n"), std::string::npos) << log;
  EXPECT_NE(log.find("it's here"), std::string::npos) << log;

  EXPECT_TRUE(RunProcess({FindExecutable("true")}, dir / "log2.txt").ok());
  EXPECT_THROW(RunProcess({dir / "missing-binary"}, dir / "log3.txt"), Error);
  EXPECT_THROW(RunProcess({FindExecutable("true")}, dir / "no/such/dir/log.txt"), Error);
}

TEST(Subprocess, KillsOnTimeout) {
  ScopedTempDir dir;
  ProcessOptions options;
  options.timeout_seconds = 0.2;
  const auto start = std::chrono::steady_clock::now();
  const ProcessStatus status =
      RunProcess({FindExecutable("sleep"), "10"}, dir / "log.txt", options);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5);
  EXPECT_TRUE(status.timed_out);
  EXPECT_FALSE(status.ok());
}

TEST(ColmapRunner, FailureNamesSubcommandAndLog) {
  ScopedTempDir dir;
  const std::string fake = FakeColmap(dir, "echo \"QT=$QT_QPA_PLATFORM args=$*\"; exit 1");
  ColmapRunner runner(dir / "logs", fake);
  const std::string error = ErrorOf([&] { runner.Run("mapper", {"--database_path", "x.db"}); });
  const std::string log = dir / "logs/mapper.log";
  EXPECT_EQ(error, "colmap mapper failed (exit code 1), see " + log);
  const std::string text = ReadFileText(log);
  EXPECT_NE(text.find("QT=offscreen args=mapper --database_path x.db"), std::string::npos) << text;
}

TEST(ColmapRunner, BuildsTheDocumentedCommandLines) {
  ScopedTempDir dir;
  // Records its arguments; "mapper" also writes two sub-models like the real one.
  const std::string fake =
      FakeColmap(dir,
                 "echo \"$*\"\n"
                 "if [ \"$1\" = mapper ]; then\n"
                 "  while [ $# -gt 0 ]; do [ \"$1\" = --output_path ] && out=$2; shift; done\n"
                 "  for m in 0 1 10; do mkdir -p $out/$m; touch $out/$m/cameras.bin; done\n"
                 "  mkdir -p $out/notes\n"
                 "fi");
  ColmapRunner runner(dir / "logs", fake);
  WriteFileAtomic(dir / "db.db", "");
  WriteFileAtomic(dir / "pairs.txt", "");
  fs::create_directories(dir / "images");

  runner.MatchesImporter(dir / "db.db", dir / "pairs.txt");
  EXPECT_NE(ReadFileText(dir / "logs/matches_importer.log")
                .find("matches_importer --log_to_stderr 1 --database_path " + dir / "db.db" +
                      " --match_list_path " + dir / "pairs.txt" +
                      " --match_type pairs --SiftMatching.use_gpu 0"),
            std::string::npos);

  const std::vector<std::string> models =
      runner.Mapper(dir / "db.db", dir / "images", dir / "sparse");
  EXPECT_EQ(models,
            (std::vector<std::string>{dir / "sparse/0", dir / "sparse/1", dir / "sparse/10"}));
  EXPECT_NE(ReadFileText(dir / "logs/mapper.log").find("--image_path " + dir / "images"),
            std::string::npos);
  // A second run into the same directory would mix old and new sub-models.
  EXPECT_NE(ErrorOf([&] {
              runner.Mapper(dir / "db.db", dir / "images", dir / "sparse");
            }).find("already holds mapper sub-models"),
            std::string::npos);

  runner.FeatureExtractor(dir / "db.db", dir / "images", {"--ImageReader.single_camera", "1"});
  EXPECT_NE(ReadFileText(dir / "logs/feature_extractor.log")
                .find("--SiftExtraction.use_gpu 0 --ImageReader.single_camera 1"),
            std::string::npos);
  runner.ExhaustiveMatcher(dir / "db.db");
  EXPECT_NE(ReadFileText(dir / "logs/exhaustive_matcher.log").find("--SiftMatching.use_gpu 0"),
            std::string::npos);

  EXPECT_NE(ErrorOf([&] {
              runner.MatchesImporter(dir / "none.db", dir / "pairs.txt");
            }).find("no such database"),
            std::string::npos);
}

TEST(ColmapRunner, MissingBinary) {
  ScopedTempDir dir;
  EXPECT_NE(ErrorOf([&] { ColmapRunner(dir / "logs", dir / "colmap"); }).find("not found"),
            std::string::npos);
  // Bare names are resolved on PATH, since the process is started by path.
  ColmapRunner runner(dir / "logs", "true");
  EXPECT_EQ(runner.binary(), FindExecutable("true"));
  runner.Run("anything", {"--flag", "1"});
}

TEST(PairsFile, WritesNamesAndRejectsWhitespace) {
  ScopedTempDir dir;
  WritePairsFile(dir / "pairs.txt", {{"a.png", "b.png"}, {"dir/c.jpg", "a.png"}});
  EXPECT_EQ(ReadFileText(dir / "pairs.txt"), "a.png b.png\ndir/c.jpg a.png\n");
  EXPECT_NE(ErrorOf([&] {
              WritePairsFile(dir / "p.txt", {{"a b.png", "c.png"}});
            }).find("whitespace"),
            std::string::npos);
  EXPECT_THROW(WritePairsFile(dir / "p.txt", {{"a.png", "a.png"}}), Error);

  Database db = Database::Create(dir / "db.db");
  db.AddCamera(DefaultSimpleRadialCamera(10, 10));
  db.AddImage("x.png", 1);
  db.AddImage("y.png", 1);
  db.AddImage("z.png", 1);
  db.WriteMatches(3, 1, {{0, 0}});
  db.WriteMatches(2, 3, {{0, 0}});
  WriteMatchedPairsFile(db, dir / "matched.txt");
  EXPECT_EQ(ReadFileText(dir / "matched.txt"), "x.png z.png\ny.png z.png\n");
}

}  // namespace
}  // namespace geodesc::colmap
