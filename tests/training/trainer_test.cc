#include "training/trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <set>
#include <sstream>

#include "dataset/scene_dataset.h"
#include "network/l2net.h"
#include "network/model_file.h"
#include "support/cpu_skip.h"
#include "support/error_of.h"
#include "support/test_images.h"
#include "support/tiny_scene.h"
#include "training/batch_sampler.h"
#include "training/train_config.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {
namespace {

class TrainerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("train");
    testing::WriteTinyScene(dir_ + "/a", "a", 40, 3, 1);
    testing::WriteTinyScene(dir_ + "/b", "b", 30, 3, 2);
    config_.match_sets = 2;
    config_.set_size = 8;
    config_.random_batch = 16;
    config_.steps = 6;
    config_.validate_every = 3;
    config_.validation_scenes = {"b"};
    config_.checkpoint_every_s = 1e9;  // only at the end of each run
    // One LibTorch thread: ctest runs two tests at once on two cores, and two
    // spinning thread pools per core made these tests several times slower.
    config_.threads = 1;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::vector<torch::Tensor> Weights(const std::string& run) {
    torch::serialize::InputArchive archive, model;
    archive.load_from(run + "/checkpoint.pt");
    archive.read("model", model);
    L2Net net;
    net->load(model);
    std::vector<torch::Tensor> out;
    for (const auto& p : net->named_parameters()) out.push_back(p.value().clone());
    for (const auto& b : net->named_buffers()) out.push_back(b.value().clone());
    return out;
  }

  TrainOptions Options(const std::string& out) {
    TrainOptions o;
    o.data_dirs = {dir_ + "/a", dir_ + "/b"};
    o.out_dir = out;
    return o;
  }

  std::string dir_;
  TrainConfig config_;
};

TEST_F(TrainerTest, ResumeIsBitIdenticalToAnUninterruptedRun) {
  struct Case {
    BatchKind batch;
    Precision precision;
    std::string tag;
  };
  for (const Case& c : {Case{BatchKind::kGeometric, Precision::kFp32, "geo"},
                        Case{BatchKind::kRandom, Precision::kFp32, "rand"},
                        Case{BatchKind::kGeometric, Precision::kBf16, "geo_bf16"}}) {
    if (c.precision == Precision::kBf16 && !Bf16Unavailable(HostCpu()).empty()) {
      std::printf("bf16 case not run: %s\n", Bf16Unavailable(HostCpu()).c_str());
      continue;
    }
    config_.batch = c.batch;
    config_.loss = c.batch == BatchKind::kGeometric ? LossKind::kGeoDesc : LossKind::kHardNet;
    config_.precision = c.precision;
    const std::string& tag = c.tag;
    TrainResult straight = Train(config_, Options(dir_ + "/straight_" + tag));
    EXPECT_EQ(straight.step, 6);
    TrainOptions first = Options(dir_ + "/split_" + tag);
    first.stop_at_step = 2;
    EXPECT_EQ(Train(config_, first).step, 2);
    // Without --resume an existing run is not overwritten.
    EXPECT_THROW(Train(config_, Options(dir_ + "/split_" + tag)), Error);
    TrainOptions second = Options(dir_ + "/split_" + tag);
    second.resume = true;
    second.stop_at_step = 4;
    EXPECT_EQ(Train(config_, second).step, 4);
    second.stop_at_step = 0;
    EXPECT_EQ(Train(config_, second).step, 6);
    std::vector<torch::Tensor> a = Weights(dir_ + "/straight_" + tag), b = Weights(dir_ + "/split_" + tag);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i], b[i])) << tag << " tensor " << i;
    // The run directory holds what a user looks at.
    for (const char* f : {"config.json", "log.csv", "curves.png", "best.gdm", "last.gdm"})
      EXPECT_TRUE(std::filesystem::exists(dir_ + "/split_" + tag + "/" + f)) << f;
    ModelFile last = ReadModelFile(dir_ + "/split_" + tag + "/last.gdm");
    EXPECT_EQ(last.card["steps"], 6);
    EXPECT_TRUE(straight.validation.contains("fpr95"));
  }
}

// A run killed before its first checkpoint leaves log rows but nothing to
// resume from: the restarted run must not append a second copy of them.
TEST_F(TrainerTest, RunKilledBeforeItsFirstCheckpointRestartsItsLog) {
  const std::string out = dir_ + "/killed";
  std::filesystem::create_directories(out);
  WriteFileAtomic(out + "/log.csv", std::string("step,loss,e1,e2,lr,patches_per_s,val_fpr95,val_accuracy\n"
                                                "1,0.9,0.9,0,0.001,100,,\n2,0.8,0.8,0,0.001,100,,\n3,0.7"));
  TrainOptions o = Options(out);
  o.resume = true;
  EXPECT_EQ(Train(config_, o).step, 6);
  std::string log = ReadFileText(out + "/log.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 7) << log;  // header + 6 steps
  EXPECT_EQ(log.find("\n3,0.7\n"), std::string::npos) << log;
}

// The checkpoint is the commit point: it is written after last.gdm, so a run
// stopped between the two (here: last.gdm cannot be written) keeps its older
// checkpoint and redoes the steps. The other order left a final checkpoint
// with a stale or missing last.gdm, and resuming at the final step trains
// nothing, so it stayed stale (found by scripts/kill_tests.sh).
TEST_F(TrainerTest, CheckpointIsWrittenOnlyAfterTheLastModel) {
  namespace fs = std::filesystem;
  Train(config_, Options(dir_ + "/straight"));
  const std::string out = dir_ + "/stopped";
  TrainOptions o = Options(out);
  o.stop_at_step = 4;
  Train(config_, o);
  const std::vector<torch::Tensor> at4 = Weights(out);
  fs::remove(out + "/last.gdm");
  fs::create_directories(out + "/last.gdm/blocker");  // the rename onto last.gdm fails
  o.resume = true;
  o.stop_at_step = 0;
  EXPECT_THROW(Train(config_, o), Error);
  const std::vector<torch::Tensor> after = Weights(out);
  for (size_t i = 0; i < at4.size(); ++i) EXPECT_TRUE(torch::equal(at4[i], after[i])) << "tensor " << i;
  fs::remove_all(out + "/last.gdm");
  EXPECT_EQ(Train(config_, o).step, 6);
  EXPECT_EQ(ReadModelFile(out + "/last.gdm").tensors.at("conv0.weight").values,
            ReadModelFile(dir_ + "/straight/last.gdm").tensors.at("conv0.weight").values);
  EXPECT_EQ(ReadModelFile(out + "/last.gdm").card["steps"], 6);
}

// Snapshots keep every snapshot_every-th step's checkpoint and model beside the
// rolling checkpoint; the last one is the final checkpoint, and a run resumed
// from an earlier one (copied in as checkpoint.pt) ends where the straight run did.
TEST_F(TrainerTest, SnapshotsKeepEveryNthStepAndResumeFromThere) {
  namespace fs = std::filesystem;
  TrainConfig config = config_;
  config.snapshot_every = 2;
  const std::string out = dir_ + "/snap";
  Train(config, Options(out));
  for (int step : {2, 4, 6}) {
    const std::string stem = out + "/snapshots/step-00000" + std::to_string(step);
    ASSERT_TRUE(fs::exists(stem + ".pt")) << stem;
    EXPECT_EQ(ReadModelFile(stem + ".gdm").card["steps"], step);
  }
  EXPECT_FALSE(fs::exists(out + "/snapshots/step-000003.pt"));
  // The last snapshot and last.gdm are one model: the same file, so the same id.
  EXPECT_EQ(ReadModelFile(out + "/snapshots/step-000006.gdm").id, ReadModelFile(out + "/last.gdm").id);
  const std::string again = dir_ + "/from-snapshot";
  fs::create_directories(again);
  fs::copy_file(out + "/config.json", again + "/config.json");
  fs::copy_file(out + "/snapshots/step-000002.pt", again + "/checkpoint.pt");
  TrainOptions o = Options(again);
  o.resume = true;
  EXPECT_EQ(Train(config, o).step, 6);
  EXPECT_EQ(ReadModelFile(again + "/last.gdm").tensors.at("conv0.weight").values,
            ReadModelFile(out + "/last.gdm").tensors.at("conv0.weight").values);
}

TEST_F(TrainerTest, ChangedConfigurationIsRefusedOnResume) {
  TrainOptions o = Options(dir_ + "/run");
  o.stop_at_step = 1;
  Train(config_, o);
  TrainConfig other = config_;
  other.alpha = 0.3;
  o.resume = true;
  EXPECT_THROW(Train(other, o), Error);
}

// The linear decay may be set on resume while it lies ahead: the result is the
// run that had it from the start. Once a step it would change is taken, it may not.
TEST_F(TrainerTest, LinearDecaySetOnResumeEqualsTheRunThatHadItFromTheStart) {
  TrainConfig decayed = config_;
  decayed.lr_linear_from = 3;
  Train(decayed, Options(dir_ + "/straight"));
  TrainOptions o = Options(dir_ + "/moved");
  o.stop_at_step = 2;
  Train(config_, o);
  o.resume = true;
  o.stop_at_step = 0;
  EXPECT_EQ(Train(decayed, o).step, 6);
  EXPECT_EQ(ReadModelFile(dir_ + "/moved/last.gdm").tensors.at("conv0.weight").values,
            ReadModelFile(dir_ + "/straight/last.gdm").tensors.at("conv0.weight").values);
  EXPECT_EQ(ReadModelFile(dir_ + "/moved/last.gdm").card["config"]["lr_linear_from"], 3);
  TrainOptions late = Options(dir_ + "/late");
  late.stop_at_step = 4;
  Train(config_, late);
  late.resume = true;
  late.stop_at_step = 0;
  const std::string e = testing::ErrorOf([&] { Train(decayed, late); });
  EXPECT_NE(e.find("lr_linear_from cannot change to 3 at step 4"), std::string::npos) << e;
}

// Where oneDNN cannot run bf16, a bf16 run is refused before it writes anything.
TEST_F(TrainerTest, Bf16RefusedBeforeAnythingIsWritten) {
  GEODESC_SKIP_WITH_BF16();
  TrainConfig bf16 = config_;
  bf16.precision = Precision::kBf16;
  const std::string e = testing::ErrorOf([&] { Train(bf16, Options(dir_ + "/refused")); });
  EXPECT_NE(e.find("train: precision bf16 needs a CPU with AVX-512"), std::string::npos) << e;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/refused"));
}

// Precision is an execution setting: a run may switch it on resume, and its
// model cards say from which step each one was used.
TEST_F(TrainerTest, PrecisionMaySwitchOnResumeAndIsRecorded) {
  GEODESC_SKIP_WITHOUT_BF16();
  TrainOptions o = Options(dir_ + "/switch");
  o.stop_at_step = 2;
  Train(config_, o);
  // A run begun before the precision key existed: its config.json lacks it.
  nlohmann::json stored = nlohmann::json::parse(ReadFileText(dir_ + "/switch/config.json"));
  stored.erase("precision");
  WriteFileAtomic(dir_ + "/switch/config.json", stored.dump(2));
  TrainConfig bf16 = config_;
  bf16.precision = Precision::kBf16;
  o.resume = true;
  o.stop_at_step = 0;
  EXPECT_EQ(Train(bf16, o).step, 6);
  ModelFile last = ReadModelFile(dir_ + "/switch/last.gdm");
  const nlohmann::json expected = nlohmann::json::parse(
      R"([{"from_step": 0, "precision": "fp32"}, {"from_step": 2, "precision": "bf16"}])");
  EXPECT_EQ(last.card["precision_log"], expected) << last.card.dump();
  EXPECT_EQ(ReadTrainConfig(dir_ + "/switch/config.json").precision, Precision::kBf16);
  for (const auto& p : last.tensors) {
    torch::Tensor t = torch::from_blob(const_cast<float*>(p.second.values.data()),
                                       {static_cast<int64_t>(p.second.values.size())});
    EXPECT_TRUE(torch::isfinite(t).all().item<bool>()) << p.first;
  }
}

// Only the model file survived (a new machine): a run started from it
// continues at its step with its weights, and says so in its cards.
TEST_F(TrainerTest, InitStartsANewRunFromAModelFilesWeightsAndStep) {
  TrainOptions o = Options(dir_ + "/first");
  o.stop_at_step = 3;
  Train(config_, o);
  const std::string start_path = dir_ + "/first/last.gdm";
  ModelFile start = ReadModelFile(start_path);
  ASSERT_EQ(start.card["steps"], 3);

  // lr 1e-12: Adam moves each weight by about 1e-12 a step, far below the fp16
  // rounding of the model file, so the convolutions must stay the model file's.
  TrainConfig frozen = config_;
  frozen.lr = 1e-12;
  TrainOptions cont = Options(dir_ + "/cont");
  cont.init_model = start_path;
  cont.init_warmup_steps = 2;
  cont.stop_at_step = 5;
  EXPECT_EQ(Train(frozen, cont).step, 5);
  // Resuming the continued run ignores the repeated --init and keeps its origin.
  cont.resume = true;
  cont.stop_at_step = 0;
  EXPECT_EQ(Train(frozen, cont).step, 6);
  ModelFile last = ReadModelFile(dir_ + "/cont/last.gdm");
  EXPECT_EQ(last.card["steps"], 6);
  EXPECT_EQ(last.card["init"]["id"], start.id);
  EXPECT_EQ(last.card["init"]["step"], 3);
  for (const auto& t : start.tensors)
    if (t.first.rfind("conv", 0) == 0) EXPECT_EQ(last.tensors.at(t.first).values, t.second.values) << t.first;
  // Without --init the same frozen run keeps its random initialisation instead.
  Train(frozen, Options(dir_ + "/fresh"));
  EXPECT_NE(ReadModelFile(dir_ + "/fresh/last.gdm").tensors.at("conv0.weight").values,
            start.tensors.at("conv0.weight").values);
  // The log holds only the steps this run made.
  std::string log = ReadFileText(dir_ + "/cont/log.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 4) << log;  // header + steps 4-6
  EXPECT_EQ(log.find("\n1,"), std::string::npos) << log;
  // The learning rate ramps up over the 2 warm-up steps, also across the resume.
  std::istringstream rows(log);
  std::string row;
  std::getline(rows, row);  // header
  std::vector<double> lr;
  while (std::getline(rows, row)) {
    std::istringstream fields(row);
    std::string field;
    for (int i = 0; i <= 4; ++i) std::getline(fields, field, ',');
    lr.push_back(std::stod(field));
  }
  ASSERT_EQ(lr.size(), 3u);
  EXPECT_NEAR(lr[0] / lr[2], 1.0 / 3, 1e-4);
  EXPECT_NEAR(lr[1] / lr[2], 2.0 / 3, 1e-4);
  EXPECT_NEAR(lr[2], frozen.lr, 1e-18);
  EXPECT_EQ(last.card["init"]["lr_warmup_steps"], 2);
}

TEST_F(TrainerTest, InitRefusesAModelAtOrPastTheRunsLastStepOrWithAnotherWindow) {
  TrainOptions o = Options(dir_ + "/done");
  Train(config_, o);  // step 6 = config_.steps
  TrainOptions cont = Options(dir_ + "/cont");
  cont.init_model = dir_ + "/done/last.gdm";
  EXPECT_THROW(Train(config_, cont), Error);
  ModelFile other = ReadModelFile(dir_ + "/done/last.gdm");
  other.window_k += 1;
  other.card["steps"] = 1;
  WriteModelFile(dir_ + "/other.gdm", other, true);
  cont.init_model = dir_ + "/other.gdm";
  EXPECT_THROW(Train(config_, cont), Error);
}

TEST_F(TrainerTest, WeightRmsIsLoggedAtEachValidation) {
  Train(config_, Options(dir_ + "/w"));  // validates at steps 3 and 6
  std::istringstream in(ReadFileText(dir_ + "/w/weights.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "step,conv0,conv1,conv2,conv3,conv4,conv5,conv6");
  std::vector<int> steps;
  while (std::getline(in, line)) {
    steps.push_back(std::stoi(line));
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 7) << line;
    std::istringstream row(line.substr(line.find(',') + 1));
    for (std::string v; std::getline(row, v, ',');) EXPECT_GT(std::stod(v), 0.0) << line;
  }
  EXPECT_EQ(steps, (std::vector<int>{3, 6}));
}

TEST_F(TrainerTest, LossDecreasesOnAnEasyScene) {
  config_.steps = 40;
  config_.validate_every = 40;
  config_.augmentation.photometric = false;
  TrainResult r = Train(config_, Options(dir_ + "/learn"));
  // Validation on the held-out scene improves over chance (1/8 for top-1 in sets of 8).
  EXPECT_GT(r.validation["matchset_accuracy"].get<double>(), 0.3);
}

TEST(BatchSampler, MatchSetsComeFromOnePairAndRandomBatchesFromDistinctTracks) {
  std::string dir = testing::MakeTempDir("sampler");
  testing::WriteTinyScene(dir + "/a", "a", 40, 3, 1);
  std::vector<SceneDataset> scenes = {ReadSceneDataset(dir + "/a")};
  BatchSampler sampler(&scenes, false);
  std::mt19937_64 rng(3);
  PairBatch g = sampler.Geometric(4, 16, rng);
  ASSERT_EQ(g.size(), 64u);
  for (int m = 0; m < 4; ++m) {
    uint32_t ia = scenes[0].records[g.a[m * 16].patch].image, ib = scenes[0].records[g.b[m * 16].patch].image;
    std::set<uint32_t> points;
    for (int k = 0; k < 16; ++k) {
      const PatchRecord& ra = scenes[0].records[g.a[m * 16 + k].patch];
      const PatchRecord& rb = scenes[0].records[g.b[m * 16 + k].patch];
      EXPECT_EQ(ra.image, ia);
      EXPECT_EQ(rb.image, ib);
      EXPECT_EQ(ra.point, rb.point);
      EXPECT_TRUE(points.insert(ra.point).second);  // no point twice in a match set
    }
  }
  PairBatch r = sampler.Random(40, rng);
  std::set<uint32_t> tracks;
  for (size_t k = 0; k < r.size(); ++k) {
    EXPECT_EQ(scenes[0].records[r.a[k].patch].point, scenes[0].records[r.b[k].patch].point);
    EXPECT_NE(r.a[k].patch, r.b[k].patch);
    tracks.insert(scenes[0].records[r.a[k].patch].point);
  }
  EXPECT_EQ(tracks.size(), 40u);
  EXPECT_THROW(sampler.Random(41, rng), Error);
  std::filesystem::remove_all(dir);
}

// A scene held in memory: `pairs` image pairs of `size` correspondences each,
// anchors on a grid of `spacing` pixels, scale 2.
SceneDataset GridScene(int pairs, int size, float spacing) {
  SceneDataset s;
  for (int p = 0; p < pairs; ++p) {
    ImagePairSet pair{0, 1, 0.5f, false, {}};
    for (int k = 0; k < size; ++k) {
      const uint32_t a = static_cast<uint32_t>(s.records.size());
      s.records.push_back({0, static_cast<uint32_t>(a / 2), spacing * (k % 30), spacing * (k / 30), 2.0f, 0});
      s.records.push_back({1, static_cast<uint32_t>(a / 2), 0, 0, 2.0f, 0});
      pair.correspondences.push_back({a, a + 1, 0.9f});
    }
    s.pairs.push_back(std::move(pair));
  }
  return s;
}

TEST(BatchSampler, MinSeparationKeepsOverlappingAnchorsOutOfASet) {
  std::vector<SceneDataset> scenes = {GridScene(1, 900, 4.0f)};
  MatchSetSampling o;
  o.min_separation = 3;  // 6 px at scale 2
  BatchSampler sampler(&scenes, false, o), plain(&scenes, false);
  std::mt19937_64 rng(5);
  auto closest = [&](const PairBatch& g, int m) {
    double best = 1e9;
    for (int i = 0; i < g.set_size; ++i)
      for (int j = 0; j < i; ++j) {
        const PatchRecord& a = scenes[0].records[g.a[m * g.set_size + i].patch];
        const PatchRecord& b = scenes[0].records[g.a[m * g.set_size + j].patch];
        best = std::min(best, std::hypot(double(a.x) - b.x, double(a.y) - b.y));
      }
    return best;
  };
  PairBatch g = sampler.Geometric(6, 32, rng), p = plain.Geometric(6, 32, rng);
  ASSERT_EQ(g.size(), 6u * 32u);
  double plain_closest = 1e9;
  for (int m = 0; m < 6; ++m) {
    EXPECT_GE(closest(g, m), 6.0) << "set " << m;
    plain_closest = std::min(plain_closest, closest(p, m));
  }
  EXPECT_LT(plain_closest, 6.0);  // without it, overlapping anchors do occur
  // A pair whose anchors all overlap still fills its set, from the set-aside rows.
  std::vector<SceneDataset> dense = {GridScene(1, 40, 0.0f)};
  BatchSampler fill(&dense, false, o);
  PairBatch f = fill.Geometric(1, 16, rng);
  std::set<uint32_t> rows;
  for (const PatchRef& r : f.a) rows.insert(r.patch);
  EXPECT_EQ(rows.size(), 16u);
  o.min_separation = -1;
  EXPECT_THROW(BatchSampler(&scenes, false, o), Error);
}

TEST(BatchSampler, BalancedDrawsScenesEquallyAndPairsByCorrespondences) {
  // Scene 0: 50 small pairs; scene 1: one large pair.
  std::vector<SceneDataset> scenes = {GridScene(50, 10, 10.0f), GridScene(1, 500, 10.0f)};
  MatchSetSampling balanced;
  balanced.balanced = true;
  auto share_of_scene_one = [&](const MatchSetSampling& o) {
    BatchSampler sampler(&scenes, false, o);
    std::mt19937_64 rng(9);
    PairBatch g = sampler.Geometric(400, 4, rng);
    int one = 0;
    for (int m = 0; m < 400; ++m) one += g.a[m * 4].scene == 1;
    return one / 400.0;
  };
  EXPECT_LT(share_of_scene_one({}), 0.1);  // 1 pair in 51
  const double share = share_of_scene_one(balanced);
  EXPECT_GT(share, 0.4);
  EXPECT_LT(share, 0.6);
}

}  // namespace
}  // namespace geodesc
