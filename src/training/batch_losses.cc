#include "training/batch_losses.h"

#include "training/losses.h"
#include "training/autocast.h"

namespace geodesc {

BatchLosses ComputeBatchLosses(L2Net& net, const TrainConfig& config, const torch::Tensor& xa,
                               const torch::Tensor& xb, const std::vector<float>& s_patch, int64_t num_sets,
                               int64_t set_size) {
  const int64_t b = xa.size(0);
  torch::Tensor f;
  {
    ScopedAutocast autocast(config.precision);
    f = net->forward(torch::cat({xa, xb}));
  }
  torch::Tensor fa = f.slice(0, 0, b), fb = f.slice(0, b, 2 * b);
  BatchLosses out;
  out.e2 = torch::zeros({});
  if (config.loss == LossKind::kGeoDesc) {
    const int64_t m = num_sets, n = set_size;
    out.e1 = StructuredLossE1(fa.view({m, n, -1}), fb.view({m, n, -1}), config.alpha);
    if (config.use_e2) {
      torch::Tensor sp = torch::from_blob(const_cast<float*>(s_patch.data()), {m, n}, torch::kFloat32).clone();
      out.e2 = GeometricLossE2(fa.view({m, n, -1}), fb.view({m, n, -1}), sp);
    }
  } else {
    out.e1 = HardNetLoss(fa, fb, config.margin);
  }
  out.loss = out.e1 + config.lambda * out.e2;
  return out;
}

}  // namespace geodesc
