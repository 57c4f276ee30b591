// The L2-Net / GeoDesc feature tower (paper §3.1, reference §1): six 3x3
// convolutions without bias, each followed by BatchNorm without affine
// parameters and ReLU (channels 32, 32, 64 s2, 64, 128 s2, 128), then an 8x8
// convolution to 128 without BN/ReLU, then L2 normalisation.
// Input N x 1 x 32 x 32 standardised patches, output N x 128 unit vectors.
// HardNet adds dropout before the 8x8 convolution in training; dropout_rate
// (0: none, the paper's tower) does the same and has no weights to store.
#pragma once

#include <torch/torch.h>

#include "network/model_file.h"

namespace geodesc {

// The tower's seven convolutions: input and output channels, stride (3x3 with
// padding 1, apart from conv6: 8x8 on the 8x8 map).
inline constexpr int kL2NetIn[7] = {1, 32, 32, 64, 64, 128, 128};
inline constexpr int kL2NetOut[7] = {32, 32, 64, 64, 128, 128, 128};
inline constexpr int kL2NetStride[7] = {1, 1, 2, 1, 2, 1, 1};

class L2NetImpl : public torch::nn::Module {
 public:
  L2NetImpl();
  torch::Tensor forward(torch::Tensor x);

  std::vector<torch::nn::Conv2d> convs;      // 7, conv0..conv6
  std::vector<torch::nn::BatchNorm2d> bns;   // 6, bn0..bn5
  double dropout_rate = 0;                   // in training mode only
};
TORCH_MODULE(L2Net);

// Copies weights and BatchNorm statistics between the module and a model file.
void LoadL2Net(const ModelFile& model, L2Net& net);
void StoreL2Net(L2Net& net, ModelFile* model);

}  // namespace geodesc
