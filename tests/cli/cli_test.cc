// End-to-end tests of the geodesc program: what a user types, what comes out.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/cuda.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include "colmap/colmap_runner.h"
#include "colmap/database.h"
#include "features/feature_file.h"
#include "network/l2net.h"
#include "network/model_file.h"
#include "dataset/scene_dataset.h"
#include "pipeline/colmap_export.h"
#include "support/run_cli.h"
#include "support/synthetic_scene.h"
#include "support/test_images.h"
#include "util/atomic_file.h"

namespace geodesc {
namespace {
namespace fs = std::filesystem;

using testing::RunCli;
using testing::RunResult;

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("cli");
    cv::Mat a = testing::TexturedImage(480, 360, 21);
    // B: A rotated by 25 degrees and scaled by 0.9 about its centre.
    H_ = cv::getRotationMatrix2D(cv::Point2f(240, 180), 25, 0.9);
    cv::Mat b;
    cv::warpAffine(a, b, H_, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    cv::imwrite(dir_ + "/a.png", a);
    cv::imwrite(dir_ + "/b.png", b);
    cv::Mat H3 = cv::Mat::eye(3, 3, CV_64F);
    H_.copyTo(H3.rowRange(0, 2));
    cv::FileStorage fs(dir_ + "/H.xml", cv::FileStorage::WRITE);
    fs << "H12" << H3;
    fs.release();
    WriteModelFile(dir_ + "/random.gdm", RandomL2NetModel(1, 12.0), true);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::vector<std::string> Files() {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) out.push_back(e.path().string());
    return out;
  }
  std::string dir_;
  cv::Mat H_;
};

TEST_F(CliTest, MatchSiftWritesJsonAndPicture) {
  RunResult r = RunCli("match --descriptor sift --geometry homography --gt-homography " + dir_ + "/H.xml --json " +
                    dir_ + "/m.json --viz " + dir_ + "/m.png " + dir_ + "/a.png " + dir_ + "/b.png");
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json j = nlohmann::json::parse(ReadFileText(dir_ + "/m.json"));
  EXPECT_GT(j["keypoints_a"].get<int>(), 500);
  EXPECT_GT(j["putative"].get<int>(), 200);
  EXPECT_GT(j["inliers"].get<int>(), 150);
  // Most putative matches are correct under the true homography.
  EXPECT_GT(j["correct"].get<double>(), 0.8 * j["putative"].get<double>());
  cv::Mat viz = cv::imread(dir_ + "/m.png");
  EXPECT_EQ(viz.cols, 960);
  // Each written file is reported on stdout, as other commands do.
  EXPECT_NE(r.output.find("wrote " + dir_ + "/m.json\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wrote " + dir_ + "/m.png\n"), std::string::npos) << r.output;
  // The report names its images, and each row holds the two keypoints'
  // coordinates after the index columns: those of the feature files extract
  // writes, and correct matches map onto each other under the true homography.
  EXPECT_EQ(j["image_a"], dir_ + "/a.png");
  EXPECT_EQ(j["image_b"], dir_ + "/b.png");
  EXPECT_EQ(j["match_columns"], nlohmann::json({"a", "b", "distance", "inlier", "xa", "ya", "xb", "yb"}));
  ASSERT_EQ(RunCli("extract --descriptor sift --out " + dir_ + "/sift " + dir_ + "/a.png " + dir_ + "/b.png").code, 0);
  const FeatureSet fa = ReadFeatureFile(dir_ + "/sift/a.png.gdf"), fb = ReadFeatureFile(dir_ + "/sift/b.png.gdf");
  size_t mapped = 0;
  for (const nlohmann::json& row : j["matches"]) {
    ASSERT_EQ(row.size(), 8u);
    const Keypoint& ka = fa.keypoints.at(row[0].get<size_t>());
    const Keypoint& kb = fb.keypoints.at(row[1].get<size_t>());
    EXPECT_NEAR(row[4].get<double>(), ka.x, 1e-3);
    EXPECT_NEAR(row[5].get<double>(), ka.y, 1e-3);
    EXPECT_NEAR(row[6].get<double>(), kb.x, 1e-3);
    EXPECT_NEAR(row[7].get<double>(), kb.y, 1e-3);
    const double x = row[4], y = row[5];
    const double bx = H_.at<double>(0, 0) * x + H_.at<double>(0, 1) * y + H_.at<double>(0, 2);
    const double by = H_.at<double>(1, 0) * x + H_.at<double>(1, 1) * y + H_.at<double>(1, 2);
    mapped += std::hypot(bx - row[6].get<double>(), by - row[7].get<double>()) < 3.0;
  }
  EXPECT_GT(static_cast<double>(mapped), 0.8 * j["putative"].get<double>());
}

// prepare-warps: a directory of photos -> a dataset the trainer reads, its
// summary on stdout and in summary.json, and the match-set picture.
TEST_F(CliTest, PrepareWarpsWritesADataset) {
  fs::create_directories(dir_ + "/photos");
  fs::copy_file(dir_ + "/a.png", dir_ + "/photos/a.png");
  RunResult r = RunCli("prepare-warps --images " + dir_ + "/photos --out " + dir_ + "/warps --warps 3 " +
                       "--max-pair-matches 100");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(ReadFileText(dir_ + "/warps/summary.json"));
  EXPECT_EQ(summary["photos"], 1);
  EXPECT_GE(summary["pairs"].get<int>(), 2) << r.output;
  EXPECT_LE(summary["correspondences"].get<int>(), 300);
  const SceneDataset d = ReadSceneDataset(dir_ + "/warps");
  EXPECT_EQ(d.pairs.size(), summary["pairs"].get<size_t>());
  EXPECT_TRUE(fs::exists(dir_ + "/warps/match_sets.png"));
  EXPECT_NE(r.output.find("\"correspondences\""), std::string::npos);
  // Cut at the default model's window (prepare's default too), whichever model that is.
  EXPECT_NEAR(summary["window_k"].get<double>(), ReadModelFile(DefaultModelPath()).window_k, 1e-9);
  r = RunCli("prepare-warps --images " + dir_ + "/photos --out " + dir_ + "/warps12 --warps 1",
             "GEODESC_MODEL=" + dir_ + "/random.gdm");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(ReadFileText(dir_ + "/warps12/summary.json"))["window_k"], 12.0);
}

TEST_F(CliTest, ExtractThenMatchFeatureFilesWithAModel) {
  RunResult r = RunCli("extract --model " + dir_ + "/random.gdm --quantize --max-keypoints 300 --out " + dir_ +
                    "/feat " + dir_ + "/a.png " + dir_ + "/b.png");
  ASSERT_EQ(r.code, 0) << r.output;
  FeatureSet f = ReadFeatureFile(dir_ + "/feat/a.png.gdf");
  EXPECT_EQ(f.size(), 300u);
  EXPECT_TRUE(f.quantized());
  EXPECT_EQ(f.kind, DescriptorKind::kGeoDesc);
  EXPECT_FALSE(f.model_id.empty());
  r = RunCli("match --json " + dir_ + "/f.json " + dir_ + "/feat/a.png.gdf " + dir_ + "/feat/b.png.gdf");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(ReadFileText(dir_ + "/f.json"))["keypoints_a"], 300);
  // SIFT features are not matched against GeoDesc ones.
  ASSERT_EQ(RunCli("extract --descriptor sift --out " + dir_ + "/sift " + dir_ + "/b.png").code, 0);
  r = RunCli("match " + dir_ + "/feat/a.png.gdf " + dir_ + "/sift/b.png.gdf");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("sift"), std::string::npos) << r.output;
}

// extract --hloc: one HDF5 file in hloc's layout, names relative to --images.
TEST_F(CliTest, ExtractWritesAnHlocFeatureFile) {
  fs::create_directories(dir_ + "/imgs");
  fs::copy_file(dir_ + "/a.png", dir_ + "/imgs/a.png");
  fs::copy_file(dir_ + "/b.png", dir_ + "/imgs/b.png");
  RunResult r = RunCli("extract --descriptor sift --max-keypoints 200 --images " + dir_ + "/imgs --hloc " + dir_ +
                       "/features.h5 --out " + dir_ + "/gdf");
  ASSERT_EQ(r.code, 0) << r.output;
  hid_t file = H5Fopen((dir_ + "/features.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  for (const char* name : {"a.png", "b.png"}) {
    hsize_t dims[2] = {0, 0};
    H5T_class_t cls;
    size_t size;
    ASSERT_GE(H5LTget_dataset_info(file, (std::string(name) + "/descriptors").c_str(), dims, &cls, &size), 0) << name;
    EXPECT_EQ(dims[0], 128u);
    EXPECT_EQ(dims[1], ReadFeatureFile(dir_ + "/gdf/" + name + ".gdf").size());
    EXPECT_EQ(dims[1], 200u);
  }
  H5Fclose(file);
  r = RunCli("extract --descriptor sift " + dir_ + "/a.png");  // neither --out nor --hloc
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("--hloc"), std::string::npos) << r.output;
}

// --device picks where matching runs: cpu gives the default's matches; cuda
// without a GPU is a one-line error, not a silent fallback.
TEST_F(CliTest, MatchDeviceFlag) {
  ASSERT_EQ(RunCli("extract --descriptor sift --out " + dir_ + "/f " + dir_ + "/a.png " + dir_ + "/b.png").code, 0);
  const std::string pair = " " + dir_ + "/f/a.png.gdf " + dir_ + "/f/b.png.gdf";
  ASSERT_EQ(RunCli("match --json " + dir_ + "/auto.json" + pair).code, 0);
  RunResult r = RunCli("match --device cpu --json " + dir_ + "/cpu.json" + pair);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto a = nlohmann::json::parse(ReadFileText(dir_ + "/auto.json"));
  const auto c = nlohmann::json::parse(ReadFileText(dir_ + "/cpu.json"));
  EXPECT_GT(c["putative"].get<int>(), 100);
  EXPECT_EQ(a["putative"], c["putative"]);
  if (!torch::cuda::is_available()) {
    r = RunCli("match --device cuda" + pair);
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.output.find("no CUDA device available"), std::string::npos) << r.output;
  }
}

// With AVX-512 hidden (as on a Zen 2 CPU): an explicit bf16 is one line and
// exit 1, auto runs fp32, and bench speed measures fp32 and says it skipped bf16.
TEST_F(CliTest, CpuFallbackWithAvx512Hidden) {
  const std::string hide = "GEODESC_CPU_DISABLE=avx512";
  const std::string pair = " --model " + dir_ + "/random.gdm --max-keypoints 400 " + dir_ + "/a.png " + dir_ + "/b.png";
  RunResult r = RunCli("match --precision bf16" + pair, hide);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_EQ(r.output.rfind("geodesc: precision bf16 needs a CPU with AVX-512", 0), 0u) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  r = RunCli("match --json " + dir_ + "/hidden.json" + pair, hide);
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_EQ(RunCli("match --precision fp32 --json " + dir_ + "/fast.json" + pair).code, 0);
  const auto hidden = nlohmann::json::parse(ReadFileText(dir_ + "/hidden.json"));
  const auto fast = nlohmann::json::parse(ReadFileText(dir_ + "/fast.json"));
  EXPECT_GT(hidden["putative"].get<int>(), 50);
  // Scalar and gathered sampling differ by rounding only.
  EXPECT_NEAR(hidden["putative"].get<double>(), fast["putative"].get<double>(), 0.05 * fast["putative"].get<double>());
  r = RunCli("bench speed --no-colmap --repeat 1 --keypoints 300 --model " + dir_ + "/random.gdm " + dir_ + "/a.png",
             hide);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("CPU: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GEODESC_CPU_DISABLE hides avx512f"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("inference optimised fp32"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("patches/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bf16 skipped: precision bf16 needs"), std::string::npos) << r.output;
  r = RunCli("match" + pair, "GEODESC_CPU_DISABLE=avx-512");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("unknown CPU feature 'avx-512'"), std::string::npos) << r.output;
}

// Bad inputs (missing, empty, truncated, wrong files; zero keypoints) are in
// bad_input_test.cc, one test per row of docs/RELIABILITY.md's table.

TEST_F(CliTest, InfoPrintsTheCard) {
  RunResult r = RunCli("info " + dir_ + "/random.gdm");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("l2net-v1"), std::string::npos);
  EXPECT_NE(r.output.find("\"steps\": 0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("trained:        random, 0 training steps\n"), std::string::npos) << r.output;
  // One value for scripts (scripts/eval_checkpoint.sh reads the step count this way).
  r = RunCli("info " + dir_ + "/random.gdm --get /steps");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output, "0\n");
  r = RunCli("info " + dir_ + "/random.gdm --get /name");
  EXPECT_EQ(r.output, "random\n");
  r = RunCli("info " + dir_ + "/random.gdm --get /no/such/key");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("has no '/no/such/key'"), std::string::npos) << r.output;
  r = RunCli("info " + dir_ + "/random.gdm --get steps");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("not a JSON pointer"), std::string::npos) << r.output;
  // The id alone, as the full listing shows it.
  const RunResult full = RunCli("info " + dir_ + "/random.gdm");
  r = RunCli("info " + dir_ + "/random.gdm --id");
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_EQ(r.output.size(), 17u) << r.output;
  EXPECT_NE(full.output.find("id:             " + r.output), std::string::npos) << full.output;
}

// info on a feature file says what made it: descriptor, model, description.
TEST_F(CliTest, InfoDescribesAFeatureFile) {
  RunResult r = RunCli("extract --model " + dir_ + "/random.gdm --max-keypoints 40 --domain-pooling 3 --out " + dir_ +
                       "/pooled " + dir_ + "/a.png");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string file = dir_ + "/pooled/a.png.gdf";
  r = RunCli("info " + file);
  ASSERT_EQ(r.code, 0) << r.output;
  const FeatureSet f = ReadFeatureFile(file);
  EXPECT_NE(r.output.find("descriptor:     geodesc, 128-d float32\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("model:          " + f.model_id + "\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("described on:   3 windows 2^0.25 apart, ours-affnet frames\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("keypoints:      " + std::to_string(f.size()) + " in a "), std::string::npos) << r.output;
  r = RunCli("info " + file + " --id");
  EXPECT_EQ(r.output, f.model_id + "\n");
  r = RunCli("info " + file + " --get /steps");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("is a feature file"), std::string::npos) << r.output;
}

// colmap-export --hloc-features/--hloc-matches: hloc's two files hold the
// database's keypoints and exactly its matches, pair by pair.
TEST_F(CliTest, ColmapExportAlsoWritesHlocFiles) {
  testing::SyntheticScene scene = testing::RenderRoomCorner();
  WriteSceneImages(scene, dir_ + "/scene");
  RunResult r = RunCli("colmap-export --descriptor sift --database " + dir_ + "/db.db --images " + dir_ +
                       "/scene --hloc-features " + dir_ + "/features.h5 --hloc-matches " + dir_ + "/matches.h5");
  ASSERT_EQ(r.code, 0) << r.output;
  colmap::Database db = colmap::Database::Open(dir_ + "/db.db", true);
  std::vector<colmap::DatabaseImage> images = db.ReadImages();
  hid_t features = H5Fopen((dir_ + "/features.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t matches = H5Fopen((dir_ + "/matches.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(features, 0);
  ASSERT_GE(matches, 0);
  auto name_of = [&](uint32_t id) {
    for (const auto& im : images)
      if (im.image_id == id) return im.name;
    return std::string();
  };
  std::vector<colmap::ImagePairInfo> pairs = db.ListMatchedPairs();
  ASSERT_GT(pairs.size(), 5u);
  for (const colmap::ImagePairInfo& p : pairs) {
    const std::string n1 = name_of(p.image_id1), n2 = name_of(p.image_id2);
    const size_t k1 = db.ReadKeypoints(p.image_id1).size();
    hsize_t dims[2] = {0, 0};
    H5T_class_t cls;
    size_t size;
    ASSERT_GE(H5LTget_dataset_info(features, (n1 + "/keypoints").c_str(), dims, &cls, &size), 0) << n1;
    EXPECT_EQ(dims[0], k1);
    std::vector<int> m0(k1);
    ASSERT_GE(H5LTread_dataset_int(matches, (n1 + "/" + n2 + "/matches0").c_str(), m0.data()), 0) << n1 << " " << n2;
    std::vector<int> want(k1, -1);
    for (const auto& m : db.ReadMatches(p.image_id1, p.image_id2)) want[m[0]] = static_cast<int>(m[1]);
    EXPECT_EQ(m0, want) << n1 << " " << n2;
  }
  H5Fclose(features);
  H5Fclose(matches);

  // A second export to a new database must not replace the hloc files unasked.
  const auto features_time = fs::last_write_time(dir_ + "/features.h5");
  for (const std::string& flags : {"--hloc-features " + dir_ + "/features.h5", "--hloc-matches " + dir_ + "/matches.h5"}) {
    r = RunCli("colmap-export --descriptor sift --database " + dir_ + "/db2.db --images " + dir_ + "/scene " + flags);
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("exists already (pass --overwrite"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ + "/db2.db"));
  }
  EXPECT_EQ(fs::last_write_time(dir_ + "/features.h5"), features_time);
  r = RunCli("colmap-export --descriptor sift --database " + dir_ + "/db2.db --images " + dir_ +
             "/scene --overwrite --hloc-features " + dir_ + "/features.h5");
  EXPECT_EQ(r.code, 0) << r.output;
}

// The export names the model that described the features (eval sfm tags its
// JSON with it, without reading the model file a second time).
TEST_F(CliTest, ColmapExportNamesItsModel) {
  fs::create_directories(dir_ + "/pair");
  fs::copy_file(dir_ + "/a.png", dir_ + "/pair/a.png");
  fs::copy_file(dir_ + "/b.png", dir_ + "/pair/b.png");
  ColmapExportOptions options;
  options.extraction.model_path = dir_ + "/random.gdm";
  options.extraction.detector.max_keypoints = 200;
  ColmapExportResult r = ExportToColmap(dir_ + "/geodesc.db", dir_ + "/pair", options);
  EXPECT_EQ(r.model_id, ReadModelFile(dir_ + "/random.gdm").id);
  EXPECT_FALSE(r.model_id.empty());
  options.extraction.kind = DescriptorKind::kSift;
  r = ExportToColmap(dir_ + "/sift.db", dir_ + "/pair", options);
  EXPECT_TRUE(r.model_id.empty());
  EXPECT_TRUE(r.model_name.empty());
}

// colmap-export writes a database that COLMAP's own mapper reconstructs from.
TEST_F(CliTest, ColmapExportReconstructsASyntheticScene) {
  if (colmap::FindColmapOrEmpty().empty()) GTEST_SKIP() << "colmap is not installed";
  testing::SyntheticScene scene = testing::RenderRoomCorner();
  WriteSceneImages(scene, dir_ + "/scene");
  RunResult r = RunCli("colmap-export --descriptor sift --database " + dir_ + "/db.db --images " + dir_ +
                    "/scene --reconstruct " + dir_ + "/sparse");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("images registered"), std::string::npos) << r.output;
  colmap::Database db = colmap::Database::Open(dir_ + "/db.db", true);
  EXPECT_EQ(db.NumRows(colmap::DatabaseTable::kImages), static_cast<int64_t>(scene.views.size()));
  EXPECT_GT(db.NumVerifiedImagePairs(), 5);
  std::vector<std::string> models = colmap::ListSubModels(dir_ + "/sparse");
  ASSERT_FALSE(models.empty());
  // model-view draws COLMAP's model and says where the picture went.
  r = RunCli("model-view " + models[0] + " --size 600 --out " + dir_ + "/view.png");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("wrote " + dir_ + "/view.png\n"), std::string::npos) << r.output;
  EXPECT_EQ(cv::imread(dir_ + "/view.png").size(), cv::Size(600, 600));
  // A second export does not overwrite the first without --overwrite.
  r = RunCli("colmap-export --descriptor sift --database " + dir_ + "/db.db --images " + dir_ + "/scene");
  EXPECT_EQ(r.code, 1);
}

// geodesc reconstruct: the main job in one command, with the reconstruction
// path's defaults (pair gate, verification at 2 px) or the paper's protocol
// (COLMAP's 4 px; here with a refinement asked for explicitly).
TEST_F(CliTest, ReconstructRunsThePathAndThePaperProtocol) {
  if (colmap::FindColmapOrEmpty().empty()) GTEST_SKIP() << "colmap is not installed";
  testing::SyntheticSceneOptions o;
  o.num_views = 5;
  WriteSceneImages(testing::RenderRoomCorner(o), dir_ + "/scene");
  RunResult r = RunCli("reconstruct --descriptor sift --images " + dir_ + "/scene --out " + dir_ + "/out");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("the reconstruction path's defaults, ratio 0.8"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pair gate on, plain matching, verification at 2 px"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sparse/0: 5/5 images"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("picture " + dir_ + "/out/model.png"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::is_regular_file(dir_ + "/out/model.png"));
  // An earlier run is not replaced without --overwrite; with it, it is.
  r = RunCli("reconstruct --descriptor sift --images " + dir_ + "/scene --out " + dir_ + "/out");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("exists already (pass --overwrite"), std::string::npos) << r.output;
  r = RunCli("reconstruct --descriptor sift --paper-protocol --refine --overwrite --images " + dir_ + "/scene --out " +
             dir_ + "/out");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("the paper's protocol, ratio off, pair gate off, plain matching, verification at 4 px, refined"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/out/sparse/refined"));
  // Bad input: one line, before any work.
  r = RunCli("reconstruct --images " + dir_ + "/none --out " + dir_ + "/o2");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("no such image directory"), std::string::npos) << r.output;
  r = RunCli("reconstruct --images " + dir_ + "/scene --out " + dir_ + "/o3 --mapper-option Mapper.x");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("expected Section.name=value"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/o3"));
  for (const char* bad : {"0", "-1", "1.5", "nan"}) {  // the ratio rule, as match's
    r = RunCli("reconstruct --images " + dir_ + "/scene --out " + dir_ + "/o4 --ratio " + bad);
    EXPECT_EQ(r.code, 1) << bad;
    EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir_ + "/o4"));
  }
}

}  // namespace
}  // namespace geodesc
