#include "network/frame_network.h"

#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "network/folded_tower.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {

namespace {

// The six 3x3 layers (state-dict indices of conv and BatchNorm), then the head.
constexpr int kIn[6] = {1, 16, 16, 32, 32, 64};
constexpr int kOut[6] = {16, 16, 32, 32, 64, 64};
constexpr int kStride[6] = {1, 1, 2, 1, 2, 1};
constexpr int kConvIndex[6] = {0, 3, 6, 9, 12, 15};
constexpr int kHeadIndex = 19;

const StateDictTensor& Tensor(const StateDict& d, const std::string& key, const std::vector<int64_t>& shape,
                              const std::string& name) {
  auto it = d.find(key);
  Check(it != d.end(), name + ": no '" + key + "' (not an AffNet / OriNet state dict)");
  Check(it->second.shape == shape, name + ": '" + key + "' has the wrong shape for this network");
  return it->second;
}

}  // namespace

const char* FrameNetworkName(FrameNetworkKind kind) { return kind == FrameNetworkKind::kAffNet ? "AffNet" : "OriNet"; }

FrameNetwork::FrameNetwork(FrameNetworkKind kind, const StateDict& weights, const NetworkOptions& options,
                           const std::string& name)
    : kind_(kind) {
  std::vector<FoldedConv> layers;
  for (int i = 0; i < 6; ++i) {
    const std::string conv = "features." + std::to_string(kConvIndex[i]);
    const std::string bn = "features." + std::to_string(kConvIndex[i] + 1);
    FoldedConv c;
    c.weight_shape = {kOut[i], kIn[i], 3, 3};
    c.weight = Tensor(weights, conv + ".weight", c.weight_shape, name).values;
    c.stride = kStride[i];
    c.padding = 1;
    FoldBatchNorm(Tensor(weights, bn + ".running_mean", {kOut[i]}, name).values,
                  Tensor(weights, bn + ".running_var", {kOut[i]}, name).values, 1e-5, &c);
    layers.push_back(std::move(c));
  }
  const std::string head = "features." + std::to_string(kHeadIndex);
  FoldedConv c;
  c.weight_shape = {outputs(), 64, 8, 8};
  c.weight = Tensor(weights, head + ".weight", c.weight_shape, name).values;
  c.bias = Tensor(weights, head + ".bias", {outputs()}, name).values;
  c.padding = kind == FrameNetworkKind::kAffNet ? 0 : 1;
  c.relu = false;
  layers.push_back(std::move(c));
  tower_ = std::make_unique<FoldedTower>(std::move(layers), options);
}

FrameNetwork::~FrameNetwork() = default;
FrameNetwork::FrameNetwork(FrameNetwork&&) noexcept = default;
FrameNetwork& FrameNetwork::operator=(FrameNetwork&&) noexcept = default;

std::string FrameNetwork::backend_name() const { return tower_->backend_name(); }

void FrameNetwork::Run(const float* patches, size_t count, float* out) const {
  c10::InferenceMode guard;
  const size_t batch = static_cast<size_t>(tower_->options().batch_size);
  const int k = outputs();
  for (size_t start = 0; start < count; start += batch) {
    const int64_t n = static_cast<int64_t>(std::min(batch, count - start));
    torch::Tensor x = torch::from_blob(const_cast<float*>(patches + start * 1024), {n, 1, 32, 32}, torch::kFloat32);
    // The authors' input_norm: torch.std is the unbiased one.
    torch::Tensor flat = x.view({n, -1});
    torch::Tensor mean = flat.mean(1).view({n, 1, 1, 1});
    torch::Tensor std = flat.std(1, /*unbiased=*/true).view({n, 1, 1, 1}) + 1e-7;
    torch::Tensor y = torch::tanh(tower_->Forward((x - mean) / std)).mean({2, 3}).contiguous();
    std::memcpy(out + start * k, y.data_ptr<float>(), static_cast<size_t>(n) * k * sizeof(float));
  }
}

FrameNetwork LoadFrameNetwork(FrameNetworkKind kind, const std::string& path, const NetworkOptions& options) {
  std::error_code ec;
  Check(std::filesystem::is_regular_file(path, ec), path + ": no " + FrameNetworkName(kind) + " weights there");
  const std::vector<uint8_t> bytes = ReadFileBytes(path);
  return FrameNetwork(kind, ParseLegacyTorchStateDict(bytes.data(), bytes.size(), path), options, path);
}

PatchFrame AffNetShape(const float* x) {
  const double a00 = 1.0 + x[0], a01 = 0.0, a10 = x[1], a11 = 1.0 + x[2];
  // The authors' abc2A + rectifyAffineTransformationUpIsUp.
  const double det = std::sqrt(std::abs(a00 * a11 - a10 * a01)) + 1e-10;
  const double b = std::sqrt(a00 * a00 + a01 * a01) + 1e-10;
  PatchFrame f;
  f.a = static_cast<float>(b / det);
  f.b = 0;
  f.c = static_cast<float>((a11 * a01 + a10 * a00) / (b * det));
  f.d = static_cast<float>(det / b);
  return f;
}

double OriNetAngle(const float* y) { return std::atan2(y[0] + 1e-8, y[1] + 1e-8); }

PatchFrame OriNetRotation(double angle) {
  const float c = static_cast<float>(std::cos(angle)), s = static_cast<float>(std::sin(angle));
  return {c, s, -s, c};
}

PatchFrame Multiply(const PatchFrame& p, const PatchFrame& q) {
  return {p.a * q.a + p.b * q.c, p.a * q.b + p.b * q.d, p.c * q.a + p.d * q.c, p.c * q.b + p.d * q.d};
}

double FrameNetworkMultiplyAddsPerPatch(FrameNetworkKind kind) {
  double total = 0;
  int size = 32;
  for (int i = 0; i < 6; ++i) {
    size /= kStride[i];
    total += static_cast<double>(size) * size * kOut[i] * kIn[i] * 9;
  }
  const int head_outputs = kind == FrameNetworkKind::kAffNet ? 1 : 9;  // 8x8 kernel on the 8x8 map
  return total + static_cast<double>(head_outputs) * 64 * 64 * (kind == FrameNetworkKind::kAffNet ? 3 : 2);
}

}  // namespace geodesc
