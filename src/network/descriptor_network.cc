#include "network/descriptor_network.h"

#include <torch/torch.h>

#include <thread>

#include "network/l2net.h"
#include "util/error.h"

namespace geodesc {

Device ParseDevice(const std::string& name) {
  if (name == "auto") return Device::kAuto;
  if (name == "cpu") return Device::kCpu;
  if (name == "cuda") return Device::kCuda;
  throw Error("unknown device '" + name + "' (expected auto, cpu or cuda)");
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

struct DescriptorNetwork::Impl {
  ModelFile model;
  NetworkOptions options;
  torch::Device device{torch::kCPU};
  std::vector<torch::Tensor> weights, biases;  // BatchNorm folded in
};

DescriptorNetwork::DescriptorNetwork(const ModelFile& model, const NetworkOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  ValidateL2Net(model, "model");
  impl_->model = model;
  impl_->options = options;
  bool cuda = torch::cuda::is_available();
  Check(!(options.device == Device::kCuda && !cuda), "--device cuda: no CUDA device available");
  if (options.device != Device::kCpu && cuda) impl_->device = torch::Device(torch::kCUDA);
  if (impl_->device.is_cpu()) {
    int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
    torch::set_num_threads(std::max(threads, 1));
  }
  auto tensor = [&](const std::string& name) {
    const TensorData& t = model.tensors.at(name);
    return torch::from_blob(const_cast<float*>(t.values.data()), t.shape, torch::kFloat32).clone();
  };
  // y = (conv(x) - mean) / sqrt(var + eps)  ==  conv'(x) + b' with
  // w' = w / sqrt(var + eps), b' = -mean / sqrt(var + eps).
  for (int i = 0; i < 7; ++i) {
    std::string l = std::to_string(i);
    torch::Tensor w = tensor("conv" + l + ".weight");
    torch::Tensor b = torch::zeros({w.size(0)});
    if (i < 6) {
      torch::Tensor inv = 1.0 / torch::sqrt(tensor("bn" + l + ".running_var") + 1e-5);
      w = w * inv.view({-1, 1, 1, 1});
      b = -tensor("bn" + l + ".running_mean") * inv;
    }
    impl_->weights.push_back(w.contiguous().to(impl_->device));
    impl_->biases.push_back(b.contiguous().to(impl_->device));
  }
}

DescriptorNetwork::~DescriptorNetwork() = default;
DescriptorNetwork::DescriptorNetwork(DescriptorNetwork&&) noexcept = default;
DescriptorNetwork& DescriptorNetwork::operator=(DescriptorNetwork&&) noexcept = default;

const ModelFile& DescriptorNetwork::model() const { return impl_->model; }

std::string DescriptorNetwork::device_name() const { return impl_->device.str(); }

void DescriptorNetwork::Describe(const float* patches, size_t count, float* out) const {
  static const int kStride[7] = {1, 1, 2, 1, 2, 1, 1};
  c10::InferenceMode guard;
  const size_t batch = static_cast<size_t>(impl_->options.batch_size);
  for (size_t start = 0; start < count; start += batch) {
    const int64_t n = static_cast<int64_t>(std::min(batch, count - start));
    torch::Tensor x = torch::from_blob(const_cast<float*>(patches + start * 1024), {n, 1, 32, 32},
                                       torch::kFloat32).to(impl_->device);
    for (int i = 0; i < 7; ++i) {
      x = torch::conv2d(x, impl_->weights[i], impl_->biases[i], kStride[i], i < 6 ? 1 : 0);
      if (i < 6) x = torch::relu_(x);
    }
    x = x.flatten(1);
    x = x / x.norm(2, 1, true).clamp_min(1e-10);
    x = x.to(torch::kCPU).contiguous();
    std::memcpy(out + start * 128, x.data_ptr<float>(), static_cast<size_t>(n) * 128 * sizeof(float));
  }
}

}  // namespace geodesc
