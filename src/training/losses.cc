#include "training/losses.h"

namespace geodesc {

torch::Tensor StructuredLossE1(const torch::Tensor& f1, const torch::Tensor& f2, double alpha) {
  const int64_t n = f1.size(1);
  torch::Tensor s = torch::bmm(f1, f2.transpose(1, 2));            // [M, N, N]
  torch::Tensor diag = s.diagonal(0, 1, 2);                        // [M, N]
  torch::Tensor l = s - alpha * torch::diag_embed(diag);           // only the diagonal changes
  torch::Tensor l_diag = l.diagonal(0, 1, 2);                      // (1 - alpha) s_ii
  torch::Tensor row = torch::relu(l - l_diag.unsqueeze(2));        // l_ij - l_ii
  torch::Tensor col = torch::relu(l - l_diag.unsqueeze(1));        // l_ij - l_jj
  torch::Tensor per_set = (row + col).sum({1, 2}) / static_cast<double>(n * (n - 1));
  return per_set.mean();
}

torch::Tensor AdaptiveMargin(const torch::Tensor& s_patch) {
  return torch::where(s_patch >= 0.5, torch::full_like(s_patch, 0.7),
                      torch::where(s_patch >= 0.2, torch::full_like(s_patch, 0.5), torch::full_like(s_patch, 0.2)));
}

torch::Tensor GeometricLossE2(const torch::Tensor& f1, const torch::Tensor& f2, const torch::Tensor& s_patch) {
  torch::Tensor s_ii = (f1 * f2).sum(2);  // [M, N]
  return torch::relu(AdaptiveMargin(s_patch) - s_ii).sum(1).mean();
}

torch::Tensor HardNetLoss(const torch::Tensor& a, const torch::Tensor& p, double margin) {
  const int64_t b = a.size(0);
  torch::Tensor sq_a = (a * a).sum(1, true), sq_p = (p * p).sum(1, true);
  torch::Tensor d = torch::sqrt(sq_a + sq_p.t() - 2.0 * torch::mm(a, p.t()) + 1e-6);  // [B, B]
  torch::Tensor pos = d.diagonal();
  torch::Tensor eye = torch::eye(b, d.options());
  // Exclude the diagonal and near-duplicates (+10), as the HardNet reference does.
  torch::Tensor masked = d + 10.0 * eye;
  masked = masked + 10.0 * (masked < 0.008).to(d.dtype());
  torch::Tensor hardest = torch::min(std::get<0>(masked.min(1)), std::get<0>(masked.min(0)));
  return torch::relu(margin + pos - hardest).mean();
}

}  // namespace geodesc
