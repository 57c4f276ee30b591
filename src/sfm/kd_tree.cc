#include "sfm/kd_tree.h"

#include <algorithm>

namespace geodesc {
namespace {
constexpr int kLeafSize = 8;
}  // namespace

KdTree3::KdTree3(std::vector<Eigen::Vector3d> points) : points_(std::move(points)) {
  order_.resize(points_.size());
  for (size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<int>(i);
  nodes_.reserve(2 * points_.size() / kLeafSize + 1);
  if (!points_.empty()) Build(0, static_cast<int>(points_.size()));
}

int KdTree3::Build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  nodes_[id].begin = begin;
  nodes_[id].end = end;
  if (end - begin <= kLeafSize) return id;

  // Split the widest extent at the median: balanced depth for any cloud shape.
  Eigen::Vector3d lo = points_[order_[begin]], hi = lo;
  for (int i = begin + 1; i < end; ++i) {
    lo = lo.cwiseMin(points_[order_[i]]);
    hi = hi.cwiseMax(points_[order_[i]]);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return points_[a][axis] < points_[b][axis]; });
  const double split = points_[order_[mid]][axis];
  const int left = Build(begin, mid);
  const int right = Build(mid, end);
  nodes_[id].axis = axis;
  nodes_[id].split = split;
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

void KdTree3::Nearest(const Eigen::Vector3d& query, int k,
                      std::vector<std::pair<double, int>>* result) const {
  result->clear();
  if (k <= 0 || points_.empty()) return;
  // A max-heap on distance holding the best k so far.
  Search(0, query, static_cast<size_t>(k), result);
  std::sort_heap(result->begin(), result->end());
}

void KdTree3::Search(int node_id, const Eigen::Vector3d& query, size_t k,
                     std::vector<std::pair<double, int>>* heap) const {
  const Node& node = nodes_[node_id];
  if (node.left < 0) {
    for (int i = node.begin; i < node.end; ++i) {
      const int index = order_[i];
      const double d = (points_[index] - query).squaredNorm();
      if (heap->size() < k) {
        heap->emplace_back(d, index);
        std::push_heap(heap->begin(), heap->end());
      } else if (d < heap->front().first) {
        std::pop_heap(heap->begin(), heap->end());
        heap->back() = {d, index};
        std::push_heap(heap->begin(), heap->end());
      }
    }
    return;
  }
  const double diff = query[node.axis] - node.split;
  const int near_child = diff < 0 ? node.left : node.right;
  const int far_child = diff < 0 ? node.right : node.left;
  Search(near_child, query, k, heap);
  if (heap->size() < k || diff * diff < heap->front().first) Search(far_child, query, k, heap);
}

}  // namespace geodesc
