#include "matching/torch/device_neighbours.h"

#include <torch/cuda.h>
#include <torch/torch.h>

#include <algorithm>
#include <limits>

#include "util/error.h"

namespace geodesc {
namespace {

torch::Device Resolve(Device device) {
  const bool cuda = torch::cuda::is_available();
  Check(!(device == Device::kCuda && !cuda), "--device cuda: no CUDA device available");
  return device != Device::kCpu && cuda ? torch::Device(torch::kCUDA) : torch::Device(torch::kCPU);
}

torch::Tensor ToDevice(const cv::Mat& m, const torch::Device& device) {
  cv::Mat c = m.isContinuous() ? m : m.clone();
  return torch::from_blob(c.ptr<float>(), {c.rows, c.cols}, torch::kFloat32).to(device, /*non_blocking=*/false,
                                                                                 /*copy=*/true);
}

template <typename T>
std::vector<T> ToVector(const torch::Tensor& t) {
  torch::Tensor c = t.to(torch::kCPU).contiguous();
  return std::vector<T>(c.data_ptr<T>(), c.data_ptr<T>() + c.numel());
}

// The k smallest of `d` along `dim` as (values, indices), padded to two with
// (inf, -1) when the dimension has a single entry.
std::pair<torch::Tensor, torch::Tensor> SmallestTwo(const torch::Tensor& d, int64_t dim) {
  const int64_t k = std::min<int64_t>(2, d.size(dim));
  auto [v, i] = torch::topk(d, k, dim, /*largest=*/false, /*sorted=*/true);
  if (k == 2) return {v, i};
  return {torch::cat({v, torch::full_like(v, std::numeric_limits<float>::infinity())}, dim),
          torch::cat({i, torch::full_like(i, -1)}, dim)};
}

}  // namespace

NeighbourTable TwoNearestNeighboursOnDevice(const cv::Mat& a, const cv::Mat& b, Device device,
                                            int64_t block_elements) {
  Check(a.type() == CV_32F && b.type() == CV_32F, "matching needs float32 descriptors");
  Check(a.empty() || b.empty() || a.cols == b.cols, "descriptor dimensions differ");
  Check(block_elements >= 1, "matching block must hold at least one distance");
  const int64_t na = a.rows, nb = b.rows;
  const float inf = std::numeric_limits<float>::infinity();
  NeighbourTable t;
  if (na == 0 || nb == 0) {
    t.a_nn1.assign(na, -1); t.a_nn2.assign(na, -1); t.a_d1.assign(na, inf); t.a_d2.assign(na, inf);
    t.b_nn1.assign(nb, -1); t.b_nn2.assign(nb, -1); t.b_d1.assign(nb, inf); t.b_d2.assign(nb, inf);
    return t;
  }
  const torch::Device dev = Resolve(device);
  torch::NoGradGuard no_grad;
  const torch::Tensor A = ToDevice(a, dev), B = ToDevice(b, dev);
  const torch::Tensor an = A.pow(2).sum(1), bn = B.pow(2).sum(1);
  const auto f32 = torch::TensorOptions().dtype(torch::kFloat32).device(dev);
  const auto i64 = torch::TensorOptions().dtype(torch::kInt64).device(dev);
  // Running top-2 of every B column over the A blocks seen so far: rows 0 and 1.
  torch::Tensor col_d = torch::full({2, nb}, inf, f32), col_i = torch::full({2, nb}, -1, i64);
  std::vector<torch::Tensor> row_d, row_i;
  const int64_t rows = std::clamp<int64_t>(block_elements / nb, 1, na);
  for (int64_t i0 = 0; i0 < na; i0 += rows) {
    const int64_t ni = std::min(rows, na - i0);
    // |a|^2 + |b|^2 - 2 a.b, clamped at 0 as rounding can make it negative.
    const torch::Tensor d =
        torch::addmm(an.slice(0, i0, i0 + ni).unsqueeze(1) + bn.unsqueeze(0), A.slice(0, i0, i0 + ni), B.t(),
                     /*beta=*/1, /*alpha=*/-2)
            .clamp_min_(0);
    auto [rd, ri] = SmallestTwo(d, 1);
    row_d.push_back(rd);
    row_i.push_back(ri);
    auto [cd, ci] = SmallestTwo(d, 0);
    ci = torch::where(ci >= 0, ci + i0, ci);
    // The block's two best per column against the two best so far.
    const torch::Tensor all_d = torch::cat({col_d, cd}, 0), all_i = torch::cat({col_i, ci}, 0);
    auto [md, order] = torch::topk(all_d, 2, 0, /*largest=*/false, /*sorted=*/true);
    col_d = md;
    col_i = all_i.gather(0, order);
  }
  const torch::Tensor rd = torch::cat(row_d, 0), ri = torch::cat(row_i, 0).to(torch::kInt32);
  t.a_d1 = ToVector<float>(rd.select(1, 0));
  t.a_d2 = ToVector<float>(rd.select(1, 1));
  t.a_nn1 = ToVector<int32_t>(ri.select(1, 0));
  t.a_nn2 = ToVector<int32_t>(ri.select(1, 1));
  const torch::Tensor ci = col_i.to(torch::kInt32);
  t.b_d1 = ToVector<float>(col_d[0]);
  t.b_d2 = ToVector<float>(col_d[1]);
  t.b_nn1 = ToVector<int32_t>(ci[0]);
  t.b_nn2 = ToVector<int32_t>(ci[1]);
  return t;
}

NeighbourSearch NeighbourSearchFor(Device device) {
  if (!Resolve(device).is_cuda()) return {};
  return [](const cv::Mat& a, const cv::Mat& b) { return TwoNearestNeighboursOnDevice(a, b, Device::kCuda); };
}

std::string MatchingDeviceName(Device device) { return Resolve(device).is_cuda() ? "cuda" : "cpu"; }

}  // namespace geodesc
