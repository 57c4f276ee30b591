#include "network/l2net.h"

#include "util/error.h"

namespace geodesc {

L2NetImpl::L2NetImpl() {
  for (int i = 0; i < 7; ++i) {
    auto opts = torch::nn::Conv2dOptions(kL2NetIn[i], kL2NetOut[i], i < 6 ? 3 : 8)
                    .stride(kL2NetStride[i]).padding(i < 6 ? 1 : 0).bias(false);
    convs.push_back(register_module("conv" + std::to_string(i), torch::nn::Conv2d(opts)));
    if (i < 6) {
      // Non-affine BN: gamma = 1, beta = 0 fixed (paper §3.1).
      bns.push_back(register_module("bn" + std::to_string(i),
                                    torch::nn::BatchNorm2d(torch::nn::BatchNorm2dOptions(kL2NetOut[i]).affine(false))));
    }
  }
}

torch::Tensor L2NetImpl::forward(torch::Tensor x) {
  for (int i = 0; i < 6; ++i) x = torch::relu(bns[i]->forward(convs[i]->forward(x)));
  if (dropout_rate > 0 && is_training()) x = torch::dropout(x, dropout_rate, /*train=*/true);
  // Normalised in fp32 also under bf16 autocast (training/autocast.h): bf16's
  // rounding (~4e-3) is larger than the losses' margins between similarities.
  x = convs[6]->forward(x).flatten(1).to(torch::kFloat32);
  return torch::nn::functional::normalize(x, torch::nn::functional::NormalizeFuncOptions().dim(1).eps(1e-10));
}

namespace {

torch::Tensor FromData(const TensorData& t) {
  return torch::from_blob(const_cast<float*>(t.values.data()), t.shape, torch::kFloat32).clone();
}

TensorData ToData(const torch::Tensor& tensor) {
  torch::Tensor c = tensor.detach().to(torch::kCPU, torch::kFloat32).contiguous();
  TensorData t;
  t.shape = c.sizes().vec();
  t.values.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  return t;
}

}  // namespace

void LoadL2Net(const ModelFile& model, L2Net& net) {
  ValidateL2Net(model, "model");
  torch::NoGradGuard no_grad;
  for (int i = 0; i < 7; ++i) {
    std::string l = std::to_string(i);
    net->convs[i]->weight.copy_(FromData(model.tensors.at("conv" + l + ".weight")));
    if (i < 6) {
      net->bns[i]->running_mean.copy_(FromData(model.tensors.at("bn" + l + ".running_mean")));
      net->bns[i]->running_var.copy_(FromData(model.tensors.at("bn" + l + ".running_var")));
    }
  }
}

void StoreL2Net(L2Net& net, ModelFile* model) {
  for (int i = 0; i < 7; ++i) {
    std::string l = std::to_string(i);
    model->tensors["conv" + l + ".weight"] = ToData(net->convs[i]->weight);
    if (i < 6) {
      model->tensors["bn" + l + ".running_mean"] = ToData(net->bns[i]->running_mean);
      model->tensors["bn" + l + ".running_var"] = ToData(net->bns[i]->running_var);
    }
  }
}

ModelFile RandomL2NetModel(uint64_t seed, double window_k) {
  torch::manual_seed(seed);
  L2Net net;
  ModelFile model;
  model.window_k = window_k;
  model.card = {{"name", "random"}, {"trained", false}, {"steps", 0}, {"seed", seed}};
  StoreL2Net(net, &model);
  return model;
}

}  // namespace geodesc
