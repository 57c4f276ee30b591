#include "network/descriptor_network.h"

#include <torch/script.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "network/l2net.h"
#include "util/cpu_features.h"
#include "util/error.h"

namespace geodesc {

namespace {


// The folded tower as TorchScript (parameters w0..w6, b0..b6), for freezing.
constexpr const char* kFoldedTowerSource = R"(
def forward(self, x):
    x = torch.relu(torch.conv2d(x, self.w0, self.b0, [1, 1], [1, 1]))
    x = torch.relu(torch.conv2d(x, self.w1, self.b1, [1, 1], [1, 1]))
    x = torch.relu(torch.conv2d(x, self.w2, self.b2, [2, 2], [1, 1]))
    x = torch.relu(torch.conv2d(x, self.w3, self.b3, [1, 1], [1, 1]))
    x = torch.relu(torch.conv2d(x, self.w4, self.b4, [2, 2], [1, 1]))
    x = torch.relu(torch.conv2d(x, self.w5, self.b5, [1, 1], [1, 1]))
    x = torch.conv2d(x, self.w6, self.b6).flatten(1)
    return x / x.norm(2, 1, True).clamp_min(1e-10)
)";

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
  NetworkOptions options;
  torch::Device device{torch::kCPU};
  torch::ScalarType dtype = torch::kFloat32;
  std::vector<torch::Tensor> weights, biases;  // BatchNorm folded in, on `device` in `dtype`
  bool optimized = false;
  // mutable: forward() on a module is not const, but it does not change the frozen graph.
  mutable torch::jit::Module graph;

  // CPU bf16: oneDNN tensors end to end, weights reordered once into oneDNN's
  // blocked layout (a plain bf16 conv2d reorders them on every call).
  bool onednn_bf16 = false;
  std::vector<torch::Tensor> packed;

  torch::Tensor OneDnnBf16(torch::Tensor x) const {
    x = x.to(torch::kBFloat16).to_mkldnn();
    for (int i = 0; i < 7; ++i) {
      const int64_t p = i < 6 ? 1 : 0;
      x = at::mkldnn_convolution(x, packed[i], biases[i], {p, p}, {kL2NetStride[i], kL2NetStride[i]}, {1, 1}, 1);
      if (i < 6) x = torch::relu_(x);
    }
    x = x.to_dense().to(torch::kFloat32).flatten(1);
    return x / x.norm(2, 1, true).clamp_min(1e-10);
  }

  torch::Tensor Functional(torch::Tensor x) const {
    x = x.to(device, dtype);
    if (dtype != torch::kFloat32) x = x.contiguous(at::MemoryFormat::ChannelsLast);
    for (int i = 0; i < 7; ++i) {
      x = torch::conv2d(x, weights[i], biases[i], kL2NetStride[i], i < 6 ? 1 : 0);
      if (i < 6) x = torch::relu_(x);
    }
    x = x.flatten(1).to(torch::kFloat32);
    return x / x.norm(2, 1, true).clamp_min(1e-10);
  }
};

DescriptorNetwork::DescriptorNetwork(const ModelFile& model, const NetworkOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  ValidateL2Net(model, "model");
  Impl& m = *impl_;
  m.model = model;
  m.options = options;
  bool cuda = torch::cuda::is_available();
  Check(!(options.device == Device::kCuda && !cuda), "--device cuda: no CUDA device available");
  if (options.device != Device::kCpu && cuda) m.device = torch::Device(torch::kCUDA);
  if (m.device.is_cpu()) SetThreads(options.threads);
  m.options.precision = ResolvePrecision(options.precision, m.device.is_cuda());
  // LibTorch's own check throws with a stack trace deep inside the first call.
  if (m.device.is_cpu() && m.options.precision == Precision::kBf16) {
    const std::string unavailable = Bf16Unavailable(HostCpu());
    Check(unavailable.empty(), unavailable);
  }
  if (m.options.precision == Precision::kBf16) m.dtype = torch::kBFloat16;
  auto tensor = [&](const std::string& name) {
    const TensorData& t = model.tensors.at(name);
    return torch::from_blob(const_cast<float*>(t.values.data()), t.shape, torch::kFloat32).clone();
  };
  // y = (conv(x) - mean) / sqrt(var + eps)  ==  conv'(x) + b' with
  // w' = w / sqrt(var + eps), b' = -mean / sqrt(var + eps).
  std::vector<torch::Tensor> w32, b32;
  for (int i = 0; i < 7; ++i) {
    std::string l = std::to_string(i);
    torch::Tensor w = tensor("conv" + l + ".weight");
    torch::Tensor b = torch::zeros({w.size(0)});
    if (i < 6) {
      torch::Tensor inv = 1.0 / torch::sqrt(tensor("bn" + l + ".running_var") + 1e-5);
      w = w * inv.view({-1, 1, 1, 1});
      b = -tensor("bn" + l + ".running_mean") * inv;
    }
    w32.push_back(w.contiguous());
    b32.push_back(b.contiguous());
    torch::Tensor wd = w.to(m.device, m.dtype);
    if (m.dtype != torch::kFloat32) wd = wd.contiguous(at::MemoryFormat::ChannelsLast);
    m.weights.push_back(wd);
    m.biases.push_back(b.to(m.device, m.dtype));
  }
  m.optimized = options.optimize && m.device.is_cpu() && m.dtype == torch::kFloat32;
  m.onednn_bf16 = options.optimize && m.device.is_cpu() && m.dtype == torch::kBFloat16;
  if (m.onednn_bf16) {
    for (int i = 0; i < 7; ++i) {
      const int64_t p = i < 6 ? 1 : 0;
      m.packed.push_back(at::mkldnn_reorder_conv2d_weight(w32[i].to(torch::kBFloat16).to_mkldnn(), {p, p},
                                                          {kL2NetStride[i], kL2NetStride[i]}, {1, 1}, 1));
    }
  }
  if (m.optimized) {
    torch::jit::Module tower("L2NetFolded");
    for (int i = 0; i < 7; ++i) {
      tower.register_parameter("w" + std::to_string(i), w32[i], false);
      tower.register_parameter("b" + std::to_string(i), b32[i], false);
    }
    tower.define(kFoldedTowerSource);
    tower.eval();
    torch::jit::Module frozen = torch::jit::freeze(tower);
    m.graph = torch::jit::optimize_for_inference(frozen);
  }
}

DescriptorNetwork::~DescriptorNetwork() = default;
DescriptorNetwork::DescriptorNetwork(DescriptorNetwork&&) noexcept = default;
DescriptorNetwork& DescriptorNetwork::operator=(DescriptorNetwork&&) noexcept = default;

const ModelFile& DescriptorNetwork::model() const { return impl_->model; }
const NetworkOptions& DescriptorNetwork::options() const { return impl_->options; }
Precision DescriptorNetwork::precision() const { return impl_->options.precision; }
std::string DescriptorNetwork::device_name() const { return impl_->device.str(); }
bool DescriptorNetwork::on_gpu() const { return impl_->device.is_cuda(); }

std::string DescriptorNetwork::backend_name() const {
  const Impl& m = *impl_;
  return std::string(m.optimized ? "optimised (frozen TorchScript) " : m.onednn_bf16 ? "oneDNN tensors " : "functional ") +
         PrecisionName(m.options.precision);
}

void DescriptorNetwork::Describe(const float* patches, size_t count, float* out) const {
  c10::InferenceMode guard;
  const size_t batch = static_cast<size_t>(impl_->options.batch_size);
  for (size_t start = 0; start < count; start += batch) {
    const int64_t n = static_cast<int64_t>(std::min(batch, count - start));
    torch::Tensor x = torch::from_blob(const_cast<float*>(patches + start * 1024), {n, 1, 32, 32}, torch::kFloat32);
    torch::Tensor y = impl_->optimized      ? impl_->graph.forward({x}).toTensor()
                      : impl_->onednn_bf16 ? impl_->OneDnnBf16(x)
                                           : impl_->Functional(x);
    y = y.to(torch::kCPU, torch::kFloat32).contiguous();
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
