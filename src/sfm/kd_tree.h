// A static kd-tree over 3D points for exact k-nearest-neighbour queries (used
// for the local PCA normals). Built once, then queried concurrently: queries
// are const and write only into caller-owned buffers.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace geodesc {

class KdTree3 {
 public:
  explicit KdTree3(std::vector<Eigen::Vector3d> points);

  size_t size() const { return points_.size(); }
  const Eigen::Vector3d& point(int index) const { return points_[index]; }

  // The min(k, size()) points nearest to `query` as (squared distance, index
  // into the constructor's points), nearest first. `result` is reused, so a
  // caller that keeps it across queries does not allocate.
  void Nearest(const Eigen::Vector3d& query, int k,
               std::vector<std::pair<double, int>>* result) const;

 private:
  struct Node {
    int begin = 0, end = 0;     // range in order_ (leaves)
    int left = -1, right = -1;  // children (inner nodes)
    int axis = 0;
    double split = 0;
  };
  int Build(int begin, int end);
  void Search(int node, const Eigen::Vector3d& query, size_t k,
              std::vector<std::pair<double, int>>* heap) const;

  std::vector<Eigen::Vector3d> points_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

}  // namespace geodesc
