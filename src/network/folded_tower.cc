#include "network/folded_tower.h"

#include <torch/script.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "util/cpu_features.h"
#include "util/error.h"

namespace geodesc {

namespace {

void SetTowerThreads(int threads) {
  int n = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  torch::set_num_threads(std::max(n, 1));
}

// The layers as TorchScript (parameters w0.., b0..), for freezing.
std::string TowerSource(const std::vector<FoldedConv>& layers) {
  std::string s = "def forward(self, x):\n";
  for (size_t i = 0; i < layers.size(); ++i) {
    const std::string l = std::to_string(i), st = std::to_string(layers[i].stride),
                      p = std::to_string(layers[i].padding);
    std::string conv = "torch.conv2d(x, self.w" + l + ", self.b" + l + ", [" + st + ", " + st + "], [" + p + ", " +
                       p + "])";
    s += "    x = " + (layers[i].relu ? "torch.relu(" + conv + ")" : conv) + "\n";
  }
  return s + "    return x\n";
}

}  // namespace

void FoldBatchNorm(const std::vector<float>& mean, const std::vector<float>& var, double eps, FoldedConv* conv) {
  const size_t out = static_cast<size_t>(conv->weight_shape.at(0));
  Check(mean.size() == out && var.size() == out, "BatchNorm statistics do not match the convolution's outputs");
  if (conv->bias.empty()) conv->bias.assign(out, 0.0f);
  const size_t per = conv->weight.size() / out;
  for (size_t o = 0; o < out; ++o) {
    const double inv = 1.0 / std::sqrt(static_cast<double>(var[o]) + eps);
    for (size_t k = 0; k < per; ++k) conv->weight[o * per + k] = static_cast<float>(conv->weight[o * per + k] * inv);
    conv->bias[o] = static_cast<float>((conv->bias[o] - mean[o]) * inv);
  }
}

struct FoldedTower::Impl {
  std::vector<FoldedConv> layers;
  NetworkOptions options;
  torch::Device device{torch::kCPU};
  torch::ScalarType dtype = torch::kFloat32;
  std::vector<torch::Tensor> weights, biases;  // on `device` in `dtype`
  bool optimized = false;
  // mutable: forward() on a module is not const, but it does not change the frozen graph.
  mutable torch::jit::Module graph;
  // CPU bf16: oneDNN tensors end to end, weights reordered once into oneDNN's
  // blocked layout (a plain bf16 conv2d reorders them on every call).
  bool onednn_bf16 = false;
  std::vector<torch::Tensor> packed;

  torch::Tensor OneDnnBf16(torch::Tensor x) const {
    x = x.to(torch::kBFloat16).to_mkldnn();
    for (size_t i = 0; i < layers.size(); ++i) {
      const int64_t p = layers[i].padding, s = layers[i].stride;
      x = at::mkldnn_convolution(x, packed[i], biases[i], {p, p}, {s, s}, {1, 1}, 1);
      if (layers[i].relu) x = torch::relu_(x);
    }
    return x.to_dense().to(torch::kFloat32);
  }

  torch::Tensor Functional(torch::Tensor x) const {
    x = x.to(device, dtype);
    if (dtype != torch::kFloat32) x = x.contiguous(at::MemoryFormat::ChannelsLast);
    for (size_t i = 0; i < layers.size(); ++i) {
      x = torch::conv2d(x, weights[i], biases[i], layers[i].stride, layers[i].padding);
      if (layers[i].relu) x = torch::relu_(x);
    }
    return x.to(torch::kCPU, torch::kFloat32);
  }
};

FoldedTower::FoldedTower(std::vector<FoldedConv> layers, const NetworkOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  Check(!layers.empty(), "a network needs at least one layer");
  Impl& m = *impl_;
  m.layers = std::move(layers);
  m.options = options;
  const bool cuda = torch::cuda::is_available();
  Check(!(options.device == Device::kCuda && !cuda), "--device cuda: no CUDA device available");
  if (options.device != Device::kCpu && cuda) m.device = torch::Device(torch::kCUDA);
  if (m.device.is_cpu()) SetTowerThreads(options.threads);
  m.options.precision = ResolvePrecision(options.precision, m.device.is_cuda());
  // LibTorch's own check throws with a stack trace deep inside the first call.
  if (m.device.is_cpu() && m.options.precision == Precision::kBf16) {
    const std::string unavailable = Bf16Unavailable(HostCpu());
    Check(unavailable.empty(), unavailable);
  }
  if (m.options.precision == Precision::kBf16) m.dtype = torch::kBFloat16;
  std::vector<torch::Tensor> w32, b32;
  for (FoldedConv& l : m.layers) {
    Check(l.weight_shape.size() == 4 && l.bias.size() == static_cast<size_t>(l.weight_shape[0]),
          "a folded convolution needs a 4-d weight and one bias per output");
    torch::Tensor w = torch::from_blob(l.weight.data(), l.weight_shape, torch::kFloat32).clone();
    torch::Tensor b = torch::from_blob(l.bias.data(), {l.weight_shape[0]}, torch::kFloat32).clone();
    w32.push_back(w);
    b32.push_back(b);
    torch::Tensor wd = w.to(m.device, m.dtype);
    if (m.dtype != torch::kFloat32) wd = wd.contiguous(at::MemoryFormat::ChannelsLast);
    m.weights.push_back(wd);
    m.biases.push_back(b.to(m.device, m.dtype));
  }
  m.optimized = options.optimize && m.device.is_cpu() && m.dtype == torch::kFloat32;
  m.onednn_bf16 = options.optimize && m.device.is_cpu() && m.dtype == torch::kBFloat16;
  if (m.onednn_bf16) {
    for (size_t i = 0; i < m.layers.size(); ++i) {
      const int64_t p = m.layers[i].padding, s = m.layers[i].stride;
      m.packed.push_back(
          at::mkldnn_reorder_conv2d_weight(w32[i].to(torch::kBFloat16).to_mkldnn(), {p, p}, {s, s}, {1, 1}, 1));
    }
  }
  if (m.optimized) {
    torch::jit::Module tower("FoldedTower");
    for (size_t i = 0; i < m.layers.size(); ++i) {
      tower.register_parameter("w" + std::to_string(i), w32[i], false);
      tower.register_parameter("b" + std::to_string(i), b32[i], false);
    }
    tower.define(TowerSource(m.layers));
    tower.eval();
    torch::jit::Module frozen = torch::jit::freeze(tower);
    m.graph = torch::jit::optimize_for_inference(frozen);
  }
}

FoldedTower::~FoldedTower() = default;
FoldedTower::FoldedTower(FoldedTower&&) noexcept = default;
FoldedTower& FoldedTower::operator=(FoldedTower&&) noexcept = default;

const NetworkOptions& FoldedTower::options() const { return impl_->options; }
std::string FoldedTower::device_name() const { return impl_->device.str(); }
bool FoldedTower::on_gpu() const { return impl_->device.is_cuda(); }

std::string FoldedTower::backend_name() const {
  const Impl& m = *impl_;
  return std::string(m.optimized ? "optimised (frozen TorchScript) " : m.onednn_bf16 ? "oneDNN tensors " : "functional ") +
         PrecisionName(m.options.precision);
}

at::Tensor FoldedTower::Forward(const at::Tensor& x) const {
  const Impl& m = *impl_;
  if (m.optimized) return m.graph.forward({x}).toTensor().contiguous();
  if (m.onednn_bf16) return m.OneDnnBf16(x).contiguous();
  return m.Functional(x).contiguous();
}

}  // namespace geodesc
