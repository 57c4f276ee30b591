#include "network/model_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>

#include "features/patch_sampler.h"

#include "network/descriptor_network.h"
#include "network/l2net.h"
#include "support/test_images.h"
#include "util/atomic_file.h"
#include "util/checksum.h"
#include "util/error.h"

namespace geodesc {
namespace {

class ModelFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("gdm"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

// A random model with non-trivial BatchNorm statistics.
ModelFile TestModel() {
  ModelFile m = RandomL2NetModel(3, kReferenceWindowK);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.2f, 2.0f);
  for (auto& [name, t] : m.tensors) {
    if (name.find("running_mean") != std::string::npos) for (float& v : t.values) v = u(rng) - 1.0f;
    if (name.find("running_var") != std::string::npos) for (float& v : t.values) v = u(rng);
  }
  return m;
}

TEST_F(ModelFileTest, RoundTripFloatAndHalf) {
  ModelFile m = TestModel();
  m.card = {{"steps", 123}, {"name", "round-trip"}};
  WriteModelFile(dir_ + "/f.gdm", m, false);
  WriteModelFile(dir_ + "/h.gdm", m, true);
  ModelFile f = LoadModel(dir_ + "/f.gdm"), h = LoadModel(dir_ + "/h.gdm");
  EXPECT_EQ(f.steps(), 123);
  EXPECT_EQ(h.name(), "round-trip");
  EXPECT_DOUBLE_EQ(f.window_k, kReferenceWindowK);
  EXPECT_FALSE(f.id.empty());
  EXPECT_NE(f.id, h.id);
  for (const auto& [name, t] : m.tensors) {
    EXPECT_EQ(f.tensors.at(name).values, t.values) << name;
    for (size_t i = 0; i < t.values.size(); ++i)
      ASSERT_NEAR(h.tensors.at(name).values[i], t.values[i], 1e-3 * std::abs(t.values[i]) + 1e-7) << name;
  }
  EXPECT_LT(std::filesystem::file_size(dir_ + "/h.gdm"), std::filesystem::file_size(dir_ + "/f.gdm") * 0.6);
}

// level_blur is stored only where it is not the default 1, so a file written
// before the field existed is rewritten byte for byte (same id).
TEST_F(ModelFileTest, LevelBlurRoundTripsAndTheDefaultIsNotWritten) {
  ModelFile m = TestModel();
  WriteModelFile(dir_ + "/default.gdm", m, true);
  const std::vector<uint8_t> bytes = ReadFileBytes(dir_ + "/default.gdm");
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()).find("level_blur"), std::string::npos);
  EXPECT_DOUBLE_EQ(LoadModel(dir_ + "/default.gdm").level_blur, 1.0);
  m.level_blur = 0.5;
  WriteModelFile(dir_ + "/half.gdm", m, true);
  EXPECT_DOUBLE_EQ(LoadModel(dir_ + "/half.gdm").level_blur, 0.5);
  m.level_blur = 0;
  WriteModelFile(dir_ + "/bad.gdm", m, true);
  EXPECT_THROW(LoadModel(dir_ + "/bad.gdm"), Error);
}

// A fresh tower's layers are at their initial scale; halving a layer halves it.
TEST(ConvWeightScales, OneAtInitialisationAndProportional) {
  ModelFile m = RandomL2NetModel(5, kReferenceWindowK);
  auto scales = ConvWeightScales(m);
  ASSERT_EQ(scales.size(), 7u);
  for (const auto& [name, s] : scales) EXPECT_NEAR(s, 1.0, name == "conv0" ? 0.2 : 0.05) << name;  // conv0: 288 weights
  EXPECT_EQ(scales[6].first, "conv6");
  for (float& v : m.tensors.at("conv3.weight").values) v *= 0.5f;
  EXPECT_NEAR(ConvWeightScales(m)[3].second, 0.5 * scales[3].second, 1e-6);
}

TEST(ModelId, IsSixteenHexDigitsWithLeadingZeros) {
  // The step-12,250 default's checksum starts with a zero digit; it once printed as 15.
  EXPECT_EQ(ModelIdFromChecksum(0x0269be2538b2c216ULL), "0269be2538b2c216");
  EXPECT_EQ(ModelIdFromChecksum(0), "0000000000000000");
  EXPECT_EQ(ModelIdFromChecksum(~0ULL), "ffffffffffffffff");
}

// Training data is cut at the default model's window: the shipped model's, or
// that of the model $GEODESC_MODEL names.
TEST_F(ModelFileTest, DefaultWindowIsTheDefaultModels) {
  const std::string shipped = DefaultModelPath();
  ASSERT_FALSE(shipped.empty()) << "no shipped models/geodesc.gdm";
  EXPECT_DOUBLE_EQ(DefaultModelWindowK(), ReadModelFile(shipped).window_k);
  const std::string own = dir_ + "/own.gdm";
  WriteModelFile(own, RandomL2NetModel(1, 12.0), true);
  const char* before = std::getenv("GEODESC_MODEL");
  const std::string saved = before ? before : "";
  ::setenv("GEODESC_MODEL", own.c_str(), 1);
  EXPECT_DOUBLE_EQ(DefaultModelWindowK(), 12.0);
  if (before) ::setenv("GEODESC_MODEL", saved.c_str(), 1); else ::unsetenv("GEODESC_MODEL");
}

TEST_F(ModelFileTest, CardWithoutNameOrStepsReadsAsEmpty) {
  ModelFile m;
  EXPECT_EQ(m.name(), "");
  EXPECT_EQ(m.steps(), 0);
  m.card = {{"name", "x"}, {"steps", 7}};
  EXPECT_EQ(m.name(), "x");
  EXPECT_EQ(m.steps(), 7);
}

TEST_F(ModelFileTest, BadFilesAreClearErrors) {
  ModelFile m = TestModel();
  WriteModelFile(dir_ + "/m.gdm", m, true);
  std::vector<uint8_t> bytes = ReadFileBytes(dir_ + "/m.gdm");
  auto error_of = [&](const std::vector<uint8_t>& b) -> std::string {
    WriteFileAtomic(dir_ + "/bad.gdm", b.data(), b.size());
    try {
      LoadModel(dir_ + "/bad.gdm");
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of(std::vector<uint8_t>(bytes.begin(), bytes.begin() + bytes.size() / 2)).find("bad.gdm"),
            std::string::npos);
  std::vector<uint8_t> v = bytes;
  v[8] = 7;
  EXPECT_NE(error_of(v).find("version 7"), std::string::npos);
  v = bytes;
  v[0] = 'P';
  EXPECT_NE(error_of(v).find("not a geodesc model"), std::string::npos);
  EXPECT_NE(error_of({}).find("too short"), std::string::npos);
  ModelFile nan = m;
  nan.tensors["conv3.weight"].values[5] = NAN;
  WriteModelFile(dir_ + "/nan.gdm", nan, false);
  EXPECT_THROW(LoadModel(dir_ + "/nan.gdm"), Error);
  ModelFile other = m;
  other.architecture = "resnet";
  WriteModelFile(dir_ + "/arch.gdm", other, false);
  EXPECT_THROW(LoadModel(dir_ + "/arch.gdm"), Error);
  ModelFile missing = m;
  missing.tensors.erase("conv6.weight");
  WriteModelFile(dir_ + "/missing.gdm", missing, false);
  EXPECT_THROW(LoadModel(dir_ + "/missing.gdm"), Error);
  EXPECT_THROW(LoadModel(dir_ + "/nothing.gdm"), Error);
  EXPECT_THROW(LoadModel(""), Error);
}

// Found by fuzzing (fuzz/regressions/model_file): numbers in the header that
// do not fit their field (9e9 or 1e30 as an int, -1 as an offset) were
// converted with undefined behaviour; now they are clear errors.
TEST_F(ModelFileTest, OutOfRangeHeaderNumbersAreClearErrors) {
  WriteModelFile(dir_ + "/m.gdm", TestModel(), true);
  const std::vector<uint8_t> bytes = ReadFileBytes(dir_ + "/m.gdm");
  uint32_t json_bytes;
  std::memcpy(&json_bytes, bytes.data() + 12, 4);
  const std::string json(bytes.begin() + 16, bytes.begin() + 16 + json_bytes);
  // Same-length edits keep the layout; the checksum is recomputed.
  auto error_of = [&](const std::string& from, const std::string& to) -> std::string {
    const size_t at = json.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    EXPECT_EQ(from.size(), to.size());
    std::vector<uint8_t> v = bytes;
    std::memcpy(v.data() + 16 + at, to.data(), to.size());
    const uint64_t sum = Fnv1a64(v.data(), v.size() - 8);
    std::memcpy(v.data() + v.size() - 8, &sum, 8);
    try {
      ParseModelFile(v.data(), v.size(), "edited.gdm");
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("\"patch_size\": 32", "\"patch_size\":9e9").find("edited.gdm: patch_size"), std::string::npos);
  EXPECT_NE(error_of("\"descriptor_dim\": 128", "\"descriptor_dim\":1e30").find("descriptor_dim"), std::string::npos);
  EXPECT_NE(error_of("\"offset\": 0", "\"offset\":-1").find("tensor offset"), std::string::npos);
}

// The inference path (BatchNorm folded into the convolutions) computes what
// the training module computes in eval mode.
TEST_F(ModelFileTest, FoldedInferenceEqualsModule) {
  ModelFile m = TestModel();
  L2Net net;
  LoadL2Net(m, net);
  net->eval();
  torch::manual_seed(1);
  torch::Tensor x = torch::randn({37, 1, 32, 32});
  torch::Tensor expected;
  {
    torch::NoGradGuard g;
    expected = net->forward(x).contiguous();
  }
  NetworkOptions o;
  o.batch_size = 16;  // several batches, the last one partial
  o.device = Device::kCpu;
  o.precision = Precision::kFp32;  // bf16 (the default where the CPU has it) agrees to ~1e-3 only
  DescriptorNetwork network(m, o);
  std::vector<float> out(37 * 128);
  network.Describe(x.data_ptr<float>(), 37, out.data());
  double max_diff = 0;
  for (int i = 0; i < 37 * 128; ++i) max_diff = std::max(max_diff, std::abs(double(out[i]) - expected.data_ptr<float>()[i]));
  EXPECT_LT(max_diff, 1e-4);
  for (int i = 0; i < 37; ++i) {
    double n = 0;
    for (int j = 0; j < 128; ++j) n += out[i * 128 + j] * out[i * 128 + j];
    EXPECT_NEAR(n, 1.0, 1e-5);
  }
  // 1.33 M weights, as reference §1 says.
  int64_t weights = 0;
  for (auto& p : net->parameters()) weights += p.numel();
  EXPECT_EQ(weights, 32 * 9 + 32 * 32 * 9 + 64 * 32 * 9 + 64 * 64 * 9 + 128 * 64 * 9 + 128 * 128 * 9 + 128 * 128 * 64);
}

}  // namespace
}  // namespace geodesc
