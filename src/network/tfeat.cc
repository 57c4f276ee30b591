#include "network/tfeat.h"

#include <torch/script.h>
#include <torch/torch.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <thread>

#include "network/model_file.h"
#include "network/torch_state_dict.h"
#include "util/atomic_file.h"
#include "util/checksum.h"
#include "util/error.h"

namespace geodesc {
namespace fs = std::filesystem;

std::string DefaultTfeatWeightsPath() {
  if (const char* env = std::getenv("GEODESC_TFEAT_WEIGHTS")) return env;
#ifdef GEODESC_SOURCE_DIR
  return (fs::path(GEODESC_SOURCE_DIR).parent_path() / "shared/models/tfeat-liberty.params").string();
#else
  return "../shared/models/tfeat-liberty.params";
#endif
}

PatchSamplerOptions TfeatSamplerOptions() {
  PatchSamplerOptions o;
  o.window_k = kTfeatWindowK;
  o.level_blur = 0.75 * kTfeatWindowK / o.patch_size;
  o.standardize = false;  // the network's instance norm standardises
  return o;
}

struct TfeatNetwork::Impl {
  std::string path, id;
  bool normalize = true;
  int batch_size = 512;
  torch::Device device{torch::kCPU};
  torch::Tensor w1, b1, w2, b2, w3, b3;
};

namespace {

// The state dict's tensors by name. The published weights are a legacy
// torch.save file (network/torch_state_dict.h); torch.save's zip format, which
// PyTorch writes since 1.6, goes through torch::pickle_load.
std::map<std::string, torch::Tensor> ReadStateDict(const std::string& path, const std::vector<char>& bytes) {
  std::map<std::string, torch::Tensor> out;
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  if (IsLegacyTorchFile(data, bytes.size())) {
    for (auto& [name, t] : ParseLegacyTorchStateDict(data, bytes.size(), path))
      out[name] = torch::from_blob(t.values.data(), t.shape, torch::kFloat32).clone();
    return out;
  }
  torch::IValue value;
  try {
    value = torch::pickle_load(bytes);
  } catch (const std::exception& e) {
    std::string what = e.what();
    throw Error(path + ": not a readable PyTorch state dict (" + what.substr(0, what.find('\n')) + ")");
  }
  Check(value.isGenericDict(), path + ": not a PyTorch state dict (no dictionary of tensors)");
  for (const auto& item : value.toGenericDict()) {
    if (item.key().isString() && item.value().isTensor())
      out[item.key().toStringRef()] = item.value().toTensor().to(torch::kFloat32).contiguous();
  }
  return out;
}

torch::Tensor Take(const std::map<std::string, torch::Tensor>& dict, const std::string& path, const std::string& name,
                   std::vector<int64_t> shape) {
  auto it = dict.find(name);
  Check(it != dict.end(), path + ": no tensor '" + name + "' (not TFeat's state dict)");
  Check(it->second.sizes().vec() == shape, path + ": tensor '" + name + "' has the wrong shape for TFeat");
  return it->second.clone();
}

}  // namespace

TfeatNetwork::TfeatNetwork(const std::string& weights_path, const NetworkOptions& options, bool normalize)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  Impl& m = *impl_;
  m.path = weights_path.empty() ? DefaultTfeatWeightsPath() : weights_path;
  m.normalize = normalize;
  m.batch_size = options.batch_size;
  std::error_code ec;
  Check(fs::is_regular_file(m.path, ec), "TFeat weights not found at " + m.path +
                                             " (tfeat-liberty.params from ../shared/models; set "
                                             "GEODESC_TFEAT_WEIGHTS or --model)");
  const std::vector<uint8_t> file = ReadFileBytes(m.path);
  const std::vector<char> bytes(file.begin(), file.end());  // torch::pickle_load's type
  m.id = "tfeat-" + ModelIdFromChecksum(Fnv1a64(file.data(), file.size())).substr(0, 10);
  const auto dict = ReadStateDict(m.path, bytes);
  m.w1 = Take(dict, m.path, "features.1.weight", {32, 1, 7, 7});
  m.b1 = Take(dict, m.path, "features.1.bias", {32});
  m.w2 = Take(dict, m.path, "features.4.weight", {64, 32, 6, 6});
  m.b2 = Take(dict, m.path, "features.4.bias", {64});
  m.w3 = Take(dict, m.path, "descr.0.weight", {128, 4096});
  m.b3 = Take(dict, m.path, "descr.0.bias", {128});
  const bool cuda = torch::cuda::is_available();
  Check(!(options.device == Device::kCuda && !cuda), "--device cuda: no CUDA device available");
  if (options.device != Device::kCpu && cuda) {
    m.device = torch::Device(torch::kCUDA);
    for (torch::Tensor* t : {&m.w1, &m.b1, &m.w2, &m.b2, &m.w3, &m.b3}) *t = t->to(m.device);
  } else {
    const int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
    torch::set_num_threads(std::max(threads, 1));
  }
}

TfeatNetwork::~TfeatNetwork() = default;
TfeatNetwork::TfeatNetwork(TfeatNetwork&&) noexcept = default;
TfeatNetwork& TfeatNetwork::operator=(TfeatNetwork&&) noexcept = default;

const std::string& TfeatNetwork::id() const { return impl_->id; }
const std::string& TfeatNetwork::path() const { return impl_->path; }

void TfeatNetwork::Describe(const float* patches, size_t count, float* out) const {
  c10::InferenceMode guard;
  const Impl& m = *impl_;
  const size_t batch = static_cast<size_t>(m.batch_size);
  for (size_t start = 0; start < count; start += batch) {
    const int64_t n = static_cast<int64_t>(std::min(batch, count - start));
    torch::Tensor x =
        torch::from_blob(const_cast<float*>(patches + start * 1024), {n, 1, 32, 32}, torch::kFloat32).to(m.device);
    // InstanceNorm2d(affine=False): per patch, biased variance, eps 1e-5.
    torch::Tensor mean = x.mean({2, 3}, true);
    torch::Tensor var = (x - mean).pow(2).mean({2, 3}, true);
    x = (x - mean) / torch::sqrt(var + 1e-5);
    x = torch::max_pool2d(torch::tanh(torch::conv2d(x, m.w1, m.b1)), {2, 2}, {2, 2});
    x = torch::tanh(torch::conv2d(x, m.w2, m.b2)).flatten(1);
    x = torch::tanh(torch::linear(x, m.w3, m.b3));
    if (m.normalize) x = x / x.norm(2, 1, true).clamp_min(1e-10);
    x = x.to(torch::kCPU).contiguous();
    std::memcpy(out + start * 128, x.data_ptr<float>(), static_cast<size_t>(n) * 128 * sizeof(float));
  }
}

}  // namespace geodesc
