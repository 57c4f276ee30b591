// The bad-input table (docs/RELIABILITY.md): one test per row. A bad input
// gives a one-line "geodesc: <file>: <problem>" error (the last line of the
// output), an exit code in
// [1, 127] and no output file (nor temporary file) left behind; the last rows
// are inputs that are not errors and give empty, valid output.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "colmap/database.h"
#include "colmap/sparse_model.h"
#include "features/feature_file.h"
#include "network/l2net.h"
#include "network/model_file.h"
#include "support/run_cli.h"
#include "support/test_images.h"
#include "support/tiny_scene.h"
#include "util/atomic_file.h"
#include "util/checksum.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;
using testing::RunCli;
using testing::RunResult;

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("bad_input");
    gray_ = testing::TexturedImage(320, 240, 5);
    cv::imwrite(dir_ + "/a.png", gray_);
    WriteModelFile(dir_ + "/random.gdm", RandomL2NetModel(1, 12.0), true);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string P(const std::string& name) const { return dir_ + "/" + name; }

  // Runs `args`, expects a one-line error mentioning every string in `expect`,
  // and none of `outputs` (nor any temporary file) left behind.
  RunResult ExpectError(const std::string& args, const std::vector<std::string>& expect,
                        const std::vector<std::string>& outputs, const std::string& prefix = "") {
    RunResult r = RunCli(args, prefix);
    EXPECT_GE(r.code, 1) << args << "\n" << r.output;
    EXPECT_LT(r.code, 128) << "killed by a signal: " << args << "\n" << r.output;
    // The error is the last line and the only "geodesc: " line; lines before
    // it are the command's progress log (prepare) or results (match).
    EXPECT_FALSE(r.output.empty()) << args;
    if (r.output.empty()) return r;
    const size_t last = r.output.rfind('\n', r.output.size() - 2);
    const std::string last_line = r.output.substr(last == std::string::npos ? 0 : last + 1);
    EXPECT_EQ(last_line.rfind("geodesc: ", 0), 0u) << r.output;
    EXPECT_EQ(last_line.back(), '\n') << r.output;
    size_t errors = 0;
    for (size_t at = 0; (at = r.output.find("geodesc: ", at)) != std::string::npos; ++at) ++errors;
    EXPECT_EQ(errors, 1u) << r.output;
    EXPECT_EQ(r.output.find("libpng"), std::string::npos) << r.output;
    for (const std::string& e : expect) EXPECT_NE(r.output.find(e), std::string::npos) << "'" << e << "' in " << r.output;
    for (const std::string& o : outputs) EXPECT_FALSE(fs::exists(o)) << o;
    for (const auto& e : fs::recursive_directory_iterator(dir_))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    return r;
  }
  std::string Extract(const std::string& image, const std::string& out = "out") {
    return "extract --descriptor sift --out " + P(out) + " " + image;
  }

  std::string dir_;
  cv::Mat gray_;
};

TEST_F(BadInput, MissingFile) {
  ExpectError(Extract(P("missing.png")), {"missing.png", "no such file"}, {P("out/missing.png.gdf")});
  ExpectError("match --descriptor sift --json " + P("o.json") + " " + P("missing.png") + " " + P("a.png"),
              {"missing.png", "no such file"}, {P("o.json")});
}

TEST_F(BadInput, EmptyFile) {
  WriteFileAtomic(P("empty.png"), std::string());
  ExpectError(Extract(P("empty.png")), {"empty.png", "empty file"}, {P("out/empty.png.gdf")});
}

TEST_F(BadInput, TruncatedImage) {
  std::vector<uint8_t> png = ReadFileBytes(P("a.png"));
  WriteFileAtomic(P("truncated.png"), png.data(), png.size() / 3);
  ExpectError(Extract(P("truncated.png")), {"truncated.png", "not a readable image"}, {P("out/truncated.png.gdf")});
  ExpectError("match --descriptor sift --viz " + P("o.png") + " " + P("truncated.png") + " " + P("a.png"),
              {"truncated.png"}, {P("o.png")});
}

TEST_F(BadInput, OnePixelImage) {
  cv::imwrite(P("dot.png"), cv::Mat(1, 1, CV_8U, cv::Scalar(7)));
  ExpectError(Extract(P("dot.png")), {"dot.png", "1x1 pixels"}, {P("out/dot.png.gdf")});
}

TEST_F(BadInput, OneRowImage) {
  cv::Mat row(1, 100000, CV_8U);
  cv::randu(row, 0, 255);
  cv::imwrite(P("row.png"), row);
  ExpectError(Extract(P("row.png")), {"row.png", "100000x1 pixels"}, {P("out/row.png.gdf")});
}

// Not errors: 16-bit and 4-channel images are converted to 8-bit grey, giving
// exactly the features of the 8-bit image they were made from.
TEST_F(BadInput, SixteenBitAndFourChannelImagesAreConverted) {
  cv::Mat deep, bgra;
  gray_.convertTo(deep, CV_16U, 257.0);  // 255 -> 65535
  cv::cvtColor(gray_, bgra, cv::COLOR_GRAY2BGRA);
  cv::imwrite(P("deep.png"), deep);
  cv::imwrite(P("bgra.png"), bgra);
  ASSERT_EQ(cv::imread(P("deep.png"), cv::IMREAD_UNCHANGED).depth(), CV_16U);
  ASSERT_EQ(cv::imread(P("bgra.png"), cv::IMREAD_UNCHANGED).channels(), 4);
  RunResult r = RunCli(Extract(P("a.png") + " " + P("deep.png") + " " + P("bgra.png")));
  ASSERT_EQ(r.code, 0) << r.output;
  FeatureSet a = ReadFeatureFile(P("out/a.png.gdf"));
  ASSERT_GT(a.size(), 100u);
  for (const char* other : {"out/deep.png.gdf", "out/bgra.png.gdf"}) {
    FeatureSet b = ReadFeatureFile(P(other));
    ASSERT_EQ(b.size(), a.size()) << other;
    EXPECT_EQ(cv::norm(a.descriptors, b.descriptors, cv::NORM_INF), 0) << other;
  }
}

TEST_F(BadInput, DirectoryWithoutImages) {
  fs::create_directories(P("empty_dir"));
  WriteFileAtomic(P("empty_dir/notes.txt"), std::string("not an image\n"));
  ExpectError("extract --descriptor sift --out " + P("out") + " --images " + P("empty_dir"),
              {"empty_dir", "no images found"}, {P("out")});
  ExpectError("colmap-export --descriptor sift --database " + P("db.db") + " --images " + P("empty_dir"),
              {"empty_dir", "no images found"}, {P("db.db")});
  ExpectError("prepare-warps --out " + P("warps") + " --images " + P("empty_dir"), {"empty_dir", "no images found"},
              {P("warps")});
}

// A failed extract removes the output directories it made; one that was
// there before stays.
TEST_F(BadInput, FailedExtractLeavesNoEmptyOutputDirectory) {
  ExpectError(Extract(P("missing.png"), "new/out"), {"missing.png", "no such file"}, {P("new")});
  fs::create_directories(P("mine"));
  ExpectError(Extract(P("missing.png"), "mine/out/"), {"missing.png", "no such file"}, {P("mine/out")});
  EXPECT_TRUE(fs::is_directory(P("mine")));
}

// colmap-export checks every output before it reads an image (the broken
// image would be the error otherwise), names the user's paths, not its
// temporary files, and leaves nothing behind.
TEST_F(BadInput, ColmapExportChecksItsOutputsBeforeTheImages) {
  fs::create_directories(P("scene"));
  fs::copy_file(P("a.png"), P("scene/a.png"));
  WriteFileAtomic(P("scene/broken.png"), std::string("not an image\n"));
  const std::string run = "colmap-export --descriptor sift --images " + P("scene");
  ExpectError(run + " --database " + P("gone/db.db"), {P("gone/db.db"), "does not exist"}, {P("gone")});
  ExpectError(run + " --database " + P("a.png/db.db"), {P("a.png/db.db"), "is not a directory"}, {});
  fs::create_directories(P("dbdir"));
  ExpectError(run + " --overwrite --database " + P("dbdir"), {P("dbdir"), "is a directory"}, {P("dbdir.pairs.txt")});
  for (const char* hloc : {" --hloc-features ", " --hloc-matches "})
    ExpectError(run + " --database " + P("db.db") + hloc + P("gone/x.h5"), {P("gone/x.h5"), "does not exist"},
                {P("db.db"), P("db.db.pairs.txt"), P("gone")});
  ExpectError(run + " --database " + P("db.db") + " --reconstruct " + P("a.png"), {P("a.png"), "not a directory"},
              {P("db.db"), P("db.db.pairs.txt")});
  // COLMAP's pair list cannot hold a name with a space.
  fs::copy_file(P("a.png"), P("scene/my photo.png"));
  RunResult r = ExpectError(run + " --database " + P("db.db"), {"'my photo.png'", "whitespace", P("db.db.pairs.txt")},
                            {P("db.db"), P("db.db.pairs.txt")});
  EXPECT_EQ(r.output.find(".tmp"), std::string::npos) << r.output;
}

// Photos without keypoints: no warp pair to keep, and no half-made dataset.
TEST_F(BadInput, PrepareWarpsWithoutCorrespondences) {
  cv::imwrite(P("grey.png"), cv::Mat(240, 320, CV_8U, cv::Scalar(128)));
  ExpectError("prepare-warps --out " + P("warps") + " --images " + P("grey.png"),
              {"warps", "no warp kept enough correspondences"}, {P("warps")});
  ExpectError("prepare-warps --out " + P("warps") + " --images " + P("gone.png"), {"gone.png", "no such image"},
              {P("warps")});
}

// Frame training needs each patch's plane and wide crop: an older scene says so in one line.
TEST_F(BadInput, TrainFramesOnVersion1Scenes) {
  testing::WriteTinyScene(P("v1a"), "v1a", 4, 2, 1);
  testing::WriteTinyScene(P("v1b"), "v1b", 4, 2, 2);
  ExpectError("train-frames --scenes " + P("v1a") + " --validation " + P("v1b") + " --out " + P("run") + " --steps 1",
              {P("v1a/index.bin"), "version 1"}, {P("run")});
}

// Domain pooling pools a patch network's descriptors: SIFT's pooled kind is dspsift.
TEST_F(BadInput, DomainPoolingOutOfRangeOrOnSift) {
  ExpectError("extract " + P("a.png") + " --descriptor sift --domain-pooling 3 --out " + P("out"),
              {"--domain-pooling", "patch descriptor"}, {P("out/a.png.gdf")});
  ExpectError("extract " + P("a.png") + " --model " + P("random.gdm") + " --domain-pooling 10 --out " + P("out"),
              {"--domain-pooling", "[1, 9]"}, {P("out/a.png.gdf")});
}

TEST_F(BadInput, NonImageWithImageExtension) {
  WriteFileAtomic(P("fake.jpg"), std::string("this is not an image, whatever the name says\n"));
  ExpectError(Extract(P("fake.jpg")), {"fake.jpg", "not a readable image"}, {P("out/fake.jpg.gdf")});
  ExpectError("info " + P("fake.jpg"), {"fake.jpg"}, {});
}

TEST_F(BadInput, ModelFileOfAnotherVersion) {
  std::vector<uint8_t> bytes = ReadFileBytes(P("random.gdm"));
  const uint32_t version = 2;
  std::memcpy(bytes.data() + 8, &version, 4);
  const uint64_t sum = Fnv1a64(bytes.data(), bytes.size() - 8);  // a well-formed v2 file
  std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  WriteFileAtomic(P("v2.gdm"), bytes.data(), bytes.size());
  ExpectError("extract --model " + P("v2.gdm") + " --out " + P("out") + " " + P("a.png"),
              {"v2.gdm", "version 2", "reads version 1"}, {P("out/a.png.gdf")});
}

TEST_F(BadInput, ModelWithNaNWeights) {
  ModelFile m = RandomL2NetModel(1, 12.0);
  m.tensors.at("conv3.weight").values[17] = std::numeric_limits<float>::quiet_NaN();
  WriteModelFile(P("nan.gdm"), m, false);
  ExpectError("extract --model " + P("nan.gdm") + " --out " + P("out") + " " + P("a.png"),
              {"nan.gdm", "conv3.weight", "NaN"}, {P("out/a.png.gdf")});
}

TEST_F(BadInput, MissingTfeatWeights) {
  ExpectError("extract --descriptor tfeat --model " + P("tfeat-liberty.params") + " --out " + P("out") + " " +
                  P("a.png"),
              {"TFeat weights not found", "tfeat-liberty.params"}, {P("out/a.png.gdf")});
  ExpectError("match --descriptor tfeat " + P("a.png") + " " + P("a.png"), {"TFeat weights not found"}, {},
              "GEODESC_TFEAT_WEIGHTS=" + P("none.params") + " ");
}

TEST_F(BadInput, FeatureFileOfAnotherModel) {
  WriteModelFile(P("other.gdm"), RandomL2NetModel(2, 12.0), true);
  ASSERT_EQ(RunCli("extract --model " + P("random.gdm") + " --max-keypoints 50 --out " + P("r") + " " + P("a.png")).code, 0);
  ASSERT_EQ(RunCli("extract --model " + P("other.gdm") + " --max-keypoints 50 --out " + P("o") + " " + P("a.png")).code, 0);
  ExpectError("match --json " + P("m.json") + " " + P("r/a.png.gdf") + " " + P("o/a.png.gdf"),
              {"r/a.png.gdf", "different models"}, {P("m.json")});
  // A feature file against an image described with another model.
  ExpectError("match --model " + P("other.gdm") + " --json " + P("m.json") + " " + P("r/a.png.gdf") + " " + P("a.png"),
              {"r/a.png.gdf", "other.gdm"}, {P("m.json")});
  // Both files from one model, but --model names another.
  ExpectError("match --model " + P("other.gdm") + " --json " + P("m.json") + " " + P("r/a.png.gdf") + " " +
                  P("r/a.png.gdf"),
              {"r/a.png.gdf", "not by --model"}, {P("m.json")});
}

TEST_F(BadInput, FeatureFileDescribedDifferently) {
  ASSERT_EQ(RunCli("extract --model " + P("random.gdm") + " --max-keypoints 50 --out " + P("r") + " " + P("a.png")).code, 0);
  ASSERT_EQ(RunCli("extract --model " + P("random.gdm") + " --max-keypoints 50 --domain-pooling 3 --out " + P("p") +
                   " " + P("a.png")).code, 0);
  ExpectError("match --json " + P("m.json") + " " + P("r/a.png.gdf") + " " + P("p/a.png.gdf"),
              {"described differently", "one window, ours-affnet frames vs 3 windows 2^0.25 apart, ours-affnet frames"},
              {P("m.json")});
  // A pooled file against an image described now on one window.
  ExpectError("match --model " + P("random.gdm") + " --json " + P("m.json") + " " + P("p/a.png.gdf") + " " + P("a.png"),
              {"described differently"}, {P("m.json")});
}

// Another process holds COLMAP's write lock (as a running COLMAP does):
// colmap-export --overwrite refuses to replace the database under it.
TEST_F(BadInput, ColmapDatabaseLockedByAnotherProcess) {
  const std::string db_path = P("db.db");
  colmap::Database::Create(db_path).Close();
  int ready[2], release[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(release), 0);
  pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    ::close(release[1]);
    sqlite3* db = nullptr;
    char ok = sqlite3_open(db_path.c_str(), &db) == SQLITE_OK &&
                      sqlite3_exec(db, "BEGIN EXCLUSIVE; INSERT INTO cameras(model, width, height, params, "
                                       "prior_focal_length) VALUES(0, 10, 10, NULL, 0)",
                                   nullptr, nullptr, nullptr) == SQLITE_OK
                  ? 'y' : 'n';
    if (::write(ready[1], &ok, 1) != 1) ::_exit(1);
    char c;
    while (::read(release[0], &c, 1) > 0) {
    }
    ::_exit(0);  // the lock dies with the process
  }
  ::close(ready[1]);
  ::close(release[0]);
  char ok = 0;
  ASSERT_EQ(::read(ready[0], &ok, 1), 1);
  ASSERT_EQ(ok, 'y');
  const auto size_before = fs::file_size(db_path);
  ExpectError("colmap-export --descriptor sift --overwrite --database " + db_path + " --images " + dir_,
              {"db.db", "database is locked by another process"}, {db_path + ".pairs.txt"});
  EXPECT_EQ(fs::file_size(db_path), size_before);  // untouched
  ::close(release[1]);
  int status = 0;
  ::waitpid(child, &status, 0);
  // Unlocked, the same command replaces it.
  RunResult r = RunCli("colmap-export --descriptor sift --overwrite --database " + db_path + " --images " + dir_);
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST_F(BadInput, SparseModelWhoseImagesAreMissing) {
  colmap::SparseModel m;
  colmap::Camera c = colmap::DefaultSimpleRadialCamera(320, 240);
  c.camera_id = 1;
  m.cameras[1] = c;
  colmap::Image im;
  im.image_id = 1;
  im.camera_id = 1;
  im.name = "gone.png";
  m.images[1] = im;
  colmap::WriteSparseModel(m, P("sparse"), colmap::ModelFormat::kBinary);
  fs::create_directories(P("images"));
  fs::copy_file(P("a.png"), P("images/a.png"));
  ExpectError("prepare --images " + P("images") + " --work " + P("work") + " --sparse " + P("sparse"),
              {"gone.png", "missing"}, {P("work/dataset/index.bin"), P("work/dataset/patches.bin")});
}

// A disk that fills up during the write: a file-size limit (ulimit -f, in
// 512-byte blocks for /bin/sh) far below the feature file's size.
TEST_F(BadInput, DiskFullDuringWrite) {
  ExpectError("extract --model " + P("random.gdm") + " --max-keypoints 300 --out " + P("out") + " " + P("a.png"),
              {"a.png.gdf", "write failed"}, {P("out/a.png.gdf")}, "ulimit -f 40;");
  ExpectError("match --descriptor sift --viz " + P("viz.png") + " " + P("a.png") + " " + P("a.png"), {"viz.png"},
              {P("viz.png")}, "ulimit -f 40;");
  ExpectError("extract --descriptor sift --hloc " + P("f.h5") + " " + P("a.png"), {"f.h5", "disk full"}, {P("f.h5")},
              "ulimit -f 40;");
}

// Flag errors keep the contract: one "geodesc: " line and exit 1 (CLI11's own
// message spans two lines and exits 104-109); --help still prints help.
TEST_F(BadInput, FlagErrorsAreOneLineAndExitOne) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {Extract(P("a.png")) + " --max-keypoints abc", "--max-keypoints"},
      {Extract(P("a.png")) + " --no-such-flag", "--no-such-flag"},
      {Extract(P("a.png")) + " --dims 129", "--dims"},
      {Extract(P("a.png")) + " --descriptor surf", "surf"},
      {Extract(P("a.png")) + " --max-image-pixels 0", "--max-image-pixels"},
      {"match --descriptor sift " + P("a.png"), "B"},
      {"no-such-command", "subcommand"}};
  for (const auto& [args, flag] : cases) {
    EXPECT_EQ(RunCli(args).code, 1) << args;
    ExpectError(args, {flag}, {P("out/a.png.gdf")});
  }
  const RunResult help = RunCli("extract --help");
  EXPECT_EQ(help.code, 0) << help.output;
  EXPECT_NE(help.output.find("--max-image-pixels"), std::string::npos) << help.output;
}

// --ratio is a threshold in (0, 1), on every command that takes it: 0,
// negative, 1 or more and NaN were silently the model's ratio (or no test).
TEST_F(BadInput, RatioOutsideTheUnitInterval) {
  ASSERT_EQ(RunCli("extract --descriptor sift --max-keypoints 80 --out " + P("f") + " " + P("a.png")).code, 0);
  const std::string gdf = P("f/a.png.gdf");
  for (const char* bad : {"0", "-1", "-0.5", "nan", "1", "1.5"}) {
    ExpectError("match --json " + P("m.json") + " --ratio=" + bad + " " + gdf + " " + gdf, {"--ratio"}, {P("m.json")});
    ExpectError("match-pairs --features " + P("f") + " --out " + P("m.gdmatches") + " --ratio=" + bad, {"--ratio"},
                {P("m.gdmatches")});
  }
  ExpectError("match --json " + P("m.json") + " --ratio=0 " + gdf + " " + gdf, {"--ratio: must be in (0, 1), got 0"},
              {P("m.json")});
  ExpectError("match --ratio 0.8 --no-ratio " + gdf + " " + gdf, {"--ratio", "--no-ratio"}, {});
  ExpectError("eval homography --descriptor sift --data " + P("none") + " --ratio=0", {"--ratio"}, {});
  // Off, a threshold, and the descriptor's own (0.8 for SIFT).
  for (const auto& [flag, want] : std::vector<std::pair<std::string, float>>{
           {"--no-ratio", 0.0f}, {"--ratio 0.7", 0.7f}, {"", 0.8f}}) {
    const RunResult r = RunCli("match --json " + P("m.json") + " " + flag + " " + gdf + " " + gdf);
    ASSERT_EQ(r.code, 0) << flag << "\n" << r.output;
    EXPECT_FLOAT_EQ(nlohmann::json::parse(ReadFileText(P("m.json")))["ratio"].get<float>(), want) << flag;
  }
}

// One NaN descriptor value was every other descriptor's nearest neighbour
// (1 match instead of hundreds); refused, under a re-sealed checksum too.
TEST_F(BadInput, NonFiniteDescriptorInFeatureFile) {
  ASSERT_EQ(RunCli("extract --descriptor sift --max-keypoints 80 --out " + P("f") + " " + P("a.png")).code, 0);
  std::vector<uint8_t> bytes = ReadFileBytes(P("f/a.png.gdf"));
  uint32_t n, dim, dtype;
  std::memcpy(&n, bytes.data() + 12, 4);
  std::memcpy(&dim, bytes.data() + 16, 4);
  std::memcpy(&dtype, bytes.data() + 20, 4);
  ASSERT_EQ(dtype, 0u);  // float32
  ASSERT_GT(n, 8u);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bytes.data() + 128 + n * 36 + 7 * dim * 4, &nan, 4);  // 36-byte keypoints
  const uint64_t sum = Fnv1a64(bytes.data(), bytes.size() - 8);
  std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  fs::create_directories(P("g"));
  WriteFileAtomic(P("g/b.png.gdf"), bytes.data(), bytes.size());
  fs::copy_file(P("f/a.png.gdf"), P("g/a.png.gdf"));
  ExpectError("match --json " + P("m.json") + " " + P("f/a.png.gdf") + " " + P("g/b.png.gdf"),
              {"b.png.gdf", "descriptor 7", "non-finite"}, {P("m.json")});
  ExpectError("match-pairs --features " + P("g") + " --out " + P("m.gdmatches"), {"b.png.gdf", "non-finite"},
              {P("m.gdmatches")});
  ExpectError("info " + P("g/b.png.gdf"), {"b.png.gdf", "non-finite"}, {});
}

// libjpeg decodes a cut-off JPEG's missing rows as flat grey with only a
// warning: half an image's keypoints, exit 0. Refused by every reader.
TEST_F(BadInput, TruncatedJpeg) {
  std::vector<uint8_t> jpeg;
  cv::imencode(".jpg", gray_, jpeg);
  fs::create_directories(P("images"));
  WriteFileAtomic(P("images/cut.jpg"), jpeg.data(), jpeg.size() / 2);
  fs::copy_file(P("a.png"), P("images/a.png"));
  ExpectError(Extract(P("images/cut.jpg")), {"cut.jpg", "truncated JPEG"}, {P("out/cut.jpg.gdf")});
  ExpectError("match --descriptor sift " + P("images/cut.jpg") + " " + P("a.png"), {"cut.jpg", "truncated JPEG"}, {});
  ExpectError("colmap-export --descriptor sift --database " + P("db.db") + " --images " + P("images"),
              {"cut.jpg", "truncated JPEG"}, {P("db.db")});
}

// A small JPEG whose header claims 20000 x 20000 pixels ran for minutes at
// 1.8 GB: refused from the header, before decoding, naming the flag.
TEST_F(BadInput, ImageAboveMaxImagePixels) {
  const std::vector<uint8_t> huge = testing::JpegClaimingSize(gray_, 20000, 20000);
  ASSERT_FALSE(huge.empty());
  fs::create_directories(P("images"));
  WriteFileAtomic(P("images/huge.jpg"), huge.data(), huge.size());
  const std::vector<std::string> expect = {"huge.jpg", "20000x20000", "--max-image-pixels 100000000"};
  ExpectError(Extract(P("images/huge.jpg")), expect, {P("out/huge.jpg.gdf")});
  ExpectError("match --descriptor sift " + P("images/huge.jpg") + " " + P("a.png"), expect, {});
  ExpectError("colmap-export --descriptor sift --database " + P("db.db") + " --images " + P("images"), expect,
              {P("db.db")});
  ExpectError(Extract(P("a.png")) + " --max-image-pixels 76799", {"a.png", "320x240", "--max-image-pixels 76799"},
              {P("out/a.png.gdf")});
  EXPECT_EQ(RunCli(Extract(P("a.png")) + " --max-image-pixels 76800").code, 0);
}

// Smaller holes: a damaged .gdf is refused as a feature file, not as an image
// or model; --max-keypoints below -1 is not "all"; --dims on feature files
// made without it is not silently ignored.
TEST_F(BadInput, FeatureFileFlagsAndDamage) {
  WriteFileAtomic(P("empty.gdf"), std::string());
  ExpectError("info " + P("empty.gdf"), {"empty.gdf", "empty file"}, {});
  WriteFileAtomic(P("bad.gdf"), std::string(200, 'x'));
  ExpectError("match --descriptor sift " + P("bad.gdf") + " " + P("a.png"), {"bad.gdf", "bad magic"}, {});
  ExpectError(Extract(P("a.png")) + " --max-keypoints=-5", {"--max-keypoints", "-1 for all"}, {P("out/a.png.gdf")});
  ASSERT_EQ(RunCli("extract --descriptor sift --max-keypoints 80 --out " + P("f") + " " + P("a.png")).code, 0);
  ExpectError("match --dims 64 " + P("f/a.png.gdf") + " " + P("f/a.png.gdf"), {"a.png.gdf", "128-d", "--dims 64"}, {});
}

TEST_F(BadInput, MaxKeypointsZeroGivesAnEmptyFile) {
  RunResult r = RunCli("extract --model " + P("random.gdm") + " --max-keypoints 0 --out " + P("z") + " " + P("a.png"));
  ASSERT_EQ(r.code, 0) << r.output;
  FeatureSet f = ReadFeatureFile(P("z/a.png.gdf"));
  EXPECT_EQ(f.size(), 0u);
  EXPECT_EQ(f.kind, DescriptorKind::kGeoDesc);
  r = RunCli("match --json " + P("z.json") + " " + P("z/a.png.gdf") + " " + P("z/a.png.gdf"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(ReadFileText(P("z.json")))["putative"], 0);
}

TEST_F(BadInput, UniformGreyImageGivesAnEmptyFile) {
  cv::imwrite(P("grey.png"), cv::Mat(200, 200, CV_8U, cv::Scalar(128)));
  RunResult r = RunCli(Extract(P("grey.png"), "e"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(ReadFeatureFile(P("e/grey.png.gdf")).size(), 0u);
  r = RunCli("extract --model " + P("random.gdm") + " --out " + P("g") + " " + P("grey.png"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(ReadFeatureFile(P("g/grey.png.gdf")).size(), 0u);
  r = RunCli("match --descriptor sift --json " + P("g.json") + " " + P("grey.png") + " " + P("a.png"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(ReadFileText(P("g.json")))["putative"], 0);
}

// Frame options a descriptor cannot take, two spellings of different frames,
// and missing network weights: one line each, nothing written.
TEST_F(BadInput, FramesOptions) {
  ExpectError("extract --descriptor sift --frames orinet --out " + P("out") + " " + P("a.png"),
              {"--frames orinet needs a patch descriptor"}, {P("out/a.png.gdf")});
  ExpectError("extract --model " + P("random.gdm") + " --upright --frames affnet --out " + P("out") + " " + P("a.png"),
              {"--upright is --frames upright, and --frames affnet was given"}, {P("out/a.png.gdf")});
  ExpectError("extract --model " + P("random.gdm") + " --upright --frames sift --out " + P("out") + " " + P("a.png"),
              {"--upright is --frames upright, and --frames sift was given"}, {P("out/a.png.gdf")});
  // reconstruct's own default (sift) is no given --frames: --upright alone is taken, and the
  // run stops at the missing folder instead.
  ExpectError("reconstruct --upright --images " + P("no-such-folder") + " --out " + P("rec"),
              {P("no-such-folder")}, {P("rec/database.db")});
  ExpectError("extract --model " + P("random.gdm") + " --frames orinet --out " + P("out") + " " + P("a.png"),
              {"OriNet weights not found at " + P("none/orinet.pth")}, {P("out/a.png.gdf")},
              "GEODESC_FRAME_WEIGHTS=" + P("none"));
  ExpectError("extract --model " + P("random.gdm") + " --frames ours --out " + P("out") + " " + P("a.png"),
              {"AffNet weights not found at " + P("none/affnet.pth") + " (the project's own"}, {P("out/a.png.gdf")},
              "GEODESC_OWN_FRAME_WEIGHTS=" + P("none"));
}

}  // namespace
}  // namespace geodesc
