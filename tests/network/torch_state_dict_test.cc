// The legacy torch.save reader: round trip through our writer, the published
// TFeat file against values read from it by Python's own pickle module, and
// damaged files as one-line errors.
#include "network/torch_state_dict.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "frames/frame_estimator.h"
#include "network/tfeat.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {
namespace {

StateDict Small() {
  StateDict d;
  d["a.weight"] = {{2, 3}, {1, 2, 3, 4, 5, 6}};
  d["a.bias"] = {{2}, {-0.5f, 0.25f}};
  d["scalar"] = {{}, {7}};
  return d;
}

TEST(LegacyTorchFile, RoundTripsThroughOurWriter) {
  const std::vector<uint8_t> bytes = LegacyTorchStateDictBytes(Small());
  ASSERT_TRUE(IsLegacyTorchFile(bytes.data(), bytes.size()));
  const StateDict back = ParseLegacyTorchStateDict(bytes.data(), bytes.size(), "small");
  ASSERT_EQ(back.size(), 3u);
  for (const auto& [name, t] : Small()) {
    EXPECT_EQ(back.at(name).shape, t.shape) << name;
    EXPECT_EQ(back.at(name).values, t.values) << name;
  }
}

// Half-precision files (torch.HalfStorage) read back to within float16's rounding, at half the size.
TEST(LegacyTorchFile, HalfPrecisionRoundTrips) {
  StateDict d = Small();
  d["a.weight"].values = {1.0f / 3, -2.71828f, 1e-3f, 65000.0f, 0.0f, -0.1f};
  const std::vector<uint8_t> full = LegacyTorchStateDictBytes(d), half = LegacyTorchStateDictBytes(d, true);
  // 2 bytes fewer a value, and "HalfStorage" is a letter shorter than "FloatStorage" (3 tensors).
  EXPECT_EQ(full.size() - half.size(), 2u * (6 + 2 + 1) + 3u);
  const StateDict back = ParseLegacyTorchStateDict(half.data(), half.size(), "half");
  ASSERT_EQ(back.size(), 3u);
  for (const auto& [name, t] : d) {
    ASSERT_EQ(back.at(name).shape, t.shape) << name;
    for (size_t i = 0; i < t.values.size(); ++i)
      EXPECT_NEAR(back.at(name).values[i], t.values[i], std::abs(t.values[i]) * 1e-3 + 1e-7) << name << " " << i;
  }
  EXPECT_NE(back.at("a.weight").values[0], d.at("a.weight").values[0]);  // rounded: it really is float16
}

TEST(LegacyTorchFile, DamagedFilesAreOneLineErrors) {
  const std::vector<uint8_t> bytes = LegacyTorchStateDictBytes(Small());
  for (size_t n = 0; n < bytes.size(); ++n) {  // every truncation
    try {
      ParseLegacyTorchStateDict(bytes.data(), n, "cut");
      ADD_FAILURE() << "a file cut at " << n << " of " << bytes.size() << " bytes was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
      EXPECT_EQ(std::string(e.what()).rfind("cut: ", 0), 0u) << e.what();
    }
  }
  std::mt19937 rng(3);
  for (int trial = 0; trial < 2000; ++trial) {  // flipped bytes: an error or a parse, never a crash
    std::vector<uint8_t> b = bytes;
    b[std::uniform_int_distribution<size_t>(0, b.size() - 1)(rng)] ^= static_cast<uint8_t>(1 + rng() % 255);
    try {
      ParseLegacyTorchStateDict(b.data(), b.size(), "flipped");
    } catch (const Error&) {
    }
  }
  const std::string zip = "PK\x03\x04 and more";
  EXPECT_FALSE(IsLegacyTorchFile(reinterpret_cast<const uint8_t*>(zip.data()), zip.size()));
}

// Values read from the published file by Python's pickle module (a reader
// that is not ours), with torch's callables replaced by stand-ins.
TEST(LegacyTorchFile, PublishedTfeatWeightsMatchPythonsPickle) {
  const std::string path = DefaultTfeatWeightsPath();
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << path << " is missing (published weights live in ../shared/models)";
  const std::vector<uint8_t> bytes = ReadFileBytes(path);
  const StateDict d = ParseLegacyTorchStateDict(bytes.data(), bytes.size(), path);
  ASSERT_EQ(d.size(), 6u);
  EXPECT_EQ(d.at("features.1.weight").shape, (std::vector<int64_t>{32, 1, 7, 7}));
  EXPECT_EQ(d.at("descr.0.weight").shape, (std::vector<int64_t>{128, 4096}));
  const std::vector<float>& w1 = d.at("features.1.weight").values;
  EXPECT_FLOAT_EQ(w1[0], 0.04302647337317467f);
  EXPECT_FLOAT_EQ(w1[1], 0.08905301243066788f);
  EXPECT_FLOAT_EQ(w1[2], -0.040092833340168f);
  EXPECT_FLOAT_EQ(w1.back(), -0.09180232882499695f);
  EXPECT_FLOAT_EQ(d.at("features.4.bias").values[0], 0.04447266086935997f);
  EXPECT_FLOAT_EQ(d.at("descr.0.weight").values[2], 0.019980959594249725f);
  EXPECT_FLOAT_EQ(d.at("descr.0.bias").values.back(), 0.031170595437288284f);
}

// The published AffNet and OriNet files are training checkpoints,
// {"epoch": N, "state_dict": {...}}: the state dict inside is what loads.
// Values read by PyTorch's own torch.load.
TEST(LegacyTorchFile, PublishedFrameNetworkCheckpointsGiveTheirStateDicts) {
  const std::string affnet = DefaultFrameWeightsPath("affnet.pth"), orinet = DefaultFrameWeightsPath("orinet.pth");
  if (!std::filesystem::exists(affnet) || !std::filesystem::exists(orinet))
    GTEST_SKIP() << affnet << " or " << orinet << " is missing (published weights live in ../shared/models)";
  std::vector<uint8_t> bytes = ReadFileBytes(affnet);
  const StateDict a = ParseLegacyTorchStateDict(bytes.data(), bytes.size(), affnet);
  EXPECT_EQ(a.size(), 20u);  // 7 convolutions (the last with a bias), 6 BatchNorms' mean and variance
  EXPECT_EQ(a.at("features.19.weight").shape, (std::vector<int64_t>{3, 64, 8, 8}));
  EXPECT_FLOAT_EQ(a.at("features.0.weight").values[0], -0.2337392121553421f);
  EXPECT_FLOAT_EQ(a.at("features.16.running_var").values.back(), 0.45038121938705444f);
  EXPECT_FLOAT_EQ(a.at("features.19.bias").values[0], -0.2514185309410095f);
  bytes = ReadFileBytes(orinet);
  const StateDict o = ParseLegacyTorchStateDict(bytes.data(), bytes.size(), orinet);
  EXPECT_EQ(o.at("features.19.weight").shape, (std::vector<int64_t>{2, 64, 8, 8}));
  EXPECT_FLOAT_EQ(o.at("features.19.bias").values.back(), 0.015805616974830627f);
}

}  // namespace
}  // namespace geodesc
