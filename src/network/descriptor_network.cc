#include "network/descriptor_network.h"

#include <torch/script.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "network/folded_tower.h"
#include "network/l2net.h"
#include "util/cpu_features.h"
#include "util/error.h"

namespace geodesc {

namespace {

void SetThreads(int threads) {
  int n = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  torch::set_num_threads(std::max(n, 1));
}

}  // namespace

Device ParseDevice(const std::string& name) {
  if (name == "auto") return Device::kAuto;
  if (name == "cpu") return Device::kCpu;
  if (name == "cuda") return Device::kCuda;
  throw Error("unknown device '" + name + "' (expected auto, cpu or cuda)");
}

Precision ParsePrecision(const std::string& name) {
  if (name == "auto") return Precision::kAuto;
  if (name == "fp32") return Precision::kFp32;
  if (name == "bf16") return Precision::kBf16;
  if (name == "int8") {
    throw Error("precision int8 is not available: this LibTorch has no quantised oneDNN/FBGEMM "
                "convolution path wired up (see docs/PERFORMANCE.md); use fp32 or bf16");
  }
  throw Error("unknown precision '" + name + "' (expected auto, fp32 or bf16)");
}

std::string PrecisionName(Precision precision) {
  return precision == Precision::kBf16 ? "bf16" : precision == Precision::kFp32 ? "fp32" : "auto";
}

Precision ResolvePrecision(Precision precision, bool cuda) {
  if (precision != Precision::kAuto) return precision;
  if (cuda) return Precision::kFp32;  // unmeasured on a GPU: keep the exact path
  // Without native bf16 dot products oneDNN emulates them, slower than fp32.
  const CpuFeatures& cpu = HostCpu();
  return cpu.avx512bf16 && Bf16Unavailable(cpu).empty() ? Precision::kBf16 : Precision::kFp32;
}

void NetworkOptions::Check() const {
  geodesc::Check(batch_size >= 1 && batch_size <= 65536, "batch size must be in [1, 65536]");
  geodesc::Check(threads >= 0, "threads must be >= 0");
}

ModelFile LoadModel(const std::string& path) {
  Check(!path.empty(), "no model file given and no default model found (models/geodesc.gdm); "
                       "pass --model or use --descriptor sift");
  ModelFile model = ReadModelFile(path);
  ValidateL2Net(model, path);
  return model;
}

double L2NetMultiplyAddsPerPatch() {
  double total = 0;
  int size = 32;
  for (int i = 0; i < 7; ++i) {
    if (i == 6) {
      total += 8.0 * 8.0 * kL2NetIn[i] * kL2NetOut[i];  // 8x8 valid convolution: one output
      break;
    }
    size /= kL2NetStride[i];
    total += static_cast<double>(size) * size * kL2NetOut[i] * kL2NetIn[i] * 9;
  }
  return total;
}

struct DescriptorNetwork::Impl {
  ModelFile model;
  std::unique_ptr<FoldedTower> tower;
};

DescriptorNetwork::DescriptorNetwork(const ModelFile& model, const NetworkOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  ValidateL2Net(model, "model");
  impl_->model = model;
  std::vector<FoldedConv> layers;
  for (int i = 0; i < 7; ++i) {
    const std::string l = std::to_string(i);
    const TensorData& w = model.tensors.at("conv" + l + ".weight");
    FoldedConv c;
    c.weight_shape = w.shape;
    c.weight = w.values;
    c.bias.assign(static_cast<size_t>(w.shape[0]), 0.0f);
    c.stride = kL2NetStride[i];
    c.padding = i < 6 ? 1 : 0;
    c.relu = i < 6;
    if (i < 6)
      FoldBatchNorm(model.tensors.at("bn" + l + ".running_mean").values, model.tensors.at("bn" + l + ".running_var").values,
                    1e-5, &c);
    layers.push_back(std::move(c));
  }
  impl_->tower = std::make_unique<FoldedTower>(std::move(layers), options);
}

DescriptorNetwork::~DescriptorNetwork() = default;
DescriptorNetwork::DescriptorNetwork(DescriptorNetwork&&) noexcept = default;
DescriptorNetwork& DescriptorNetwork::operator=(DescriptorNetwork&&) noexcept = default;

const ModelFile& DescriptorNetwork::model() const { return impl_->model; }
const NetworkOptions& DescriptorNetwork::options() const { return impl_->tower->options(); }
Precision DescriptorNetwork::precision() const { return impl_->tower->options().precision; }
std::string DescriptorNetwork::device_name() const { return impl_->tower->device_name(); }
bool DescriptorNetwork::on_gpu() const { return impl_->tower->on_gpu(); }
std::string DescriptorNetwork::backend_name() const { return impl_->tower->backend_name(); }

void DescriptorNetwork::Describe(const float* patches, size_t count, float* out) const {
  c10::InferenceMode guard;
  const size_t batch = static_cast<size_t>(options().batch_size);
  for (size_t start = 0; start < count; start += batch) {
    const int64_t n = static_cast<int64_t>(std::min(batch, count - start));
    torch::Tensor x = torch::from_blob(const_cast<float*>(patches + start * 1024), {n, 1, 32, 32}, torch::kFloat32);
    torch::Tensor y = impl_->tower->Forward(x).flatten(1);
    y = (y / y.norm(2, 1, true).clamp_min(1e-10)).contiguous();
    std::memcpy(out + start * 128, y.data_ptr<float>(), static_cast<size_t>(n) * 128 * sizeof(float));
  }
}

std::string QuantizedEngines() {
  std::string names;
  for (at::QEngine e : at::globalContext().supportedQEngines()) {
    if (!names.empty()) names += ", ";
    names += c10::toString(e);
  }
  return names.empty() ? "none" : names;
}

GemmCeiling MeasureGemmCeiling(int repeats, int threads, bool bf16) {
  SetThreads(threads);
  c10::InferenceMode guard;
  auto seconds = [](auto&& f) {
    auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // 1x1 convolution = GEMM of (16 * 32 * 32) x 256 by 256 x 256: 4.3 GFLOP. On
  // oneDNN tensors with prepacked weights, so that no layout reorder is timed.
  const double conv_flop = 2.0 * 16 * 32 * 32 * 256 * 256;
  auto gemm_conv = [](torch::ScalarType type) {
    torch::Tensor x = torch::randn({16, 256, 32, 32}).to(type).to_mkldnn();
    torch::Tensor w = at::mkldnn_reorder_conv2d_weight(torch::randn({256, 256, 1, 1}).to(type).to_mkldnn(), {0, 0},
                                                       {1, 1}, {1, 1}, 1);
    return std::make_pair(x, w);
  };
  const std::pair<torch::Tensor, torch::Tensor> f32 = gemm_conv(torch::kFloat32),
                                                b16 = bf16 ? gemm_conv(torch::kBFloat16) : f32;
  const torch::Tensor &x = f32.first, &w = f32.second, &xb = b16.first, &wb = b16.second;
  auto conv = [](const torch::Tensor& in, const torch::Tensor& weight) {
    return at::mkldnn_convolution(in, weight, {}, {0, 0}, {1, 1}, {1, 1}, 1);
  };
  torch::Tensor a = torch::randn({2048, 1024}), b = torch::randn({1024, 1024});
  const double mm_flop = 2.0 * 2048 * 1024 * 1024;
  conv(x, w);  // create the oneDNN primitives outside the timing
  if (bf16) conv(xb, wb);
  torch::mm(a, b);
  // Medians of interleaved calls: on a shared machine the best call measures a
  // moment of luck, not the rate the network can expect.
  std::vector<double> t_conv, t_conv_bf16, t_mm;
  for (int r = 0; r < std::max(1, repeats); ++r) {
    t_conv.push_back(seconds([&] { conv(x, w); }));
    if (bf16) t_conv_bf16.push_back(seconds([&] { conv(xb, wb); }));
    t_mm.push_back(seconds([&] { torch::mm(a, b); }));
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  return {conv_flop / median(t_conv) / 1e9, mm_flop / median(t_mm) / 1e9,
          bf16 ? conv_flop / median(t_conv_bf16) / 1e9 : 0.0};
}

}  // namespace geodesc
