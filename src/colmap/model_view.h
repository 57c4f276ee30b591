// A picture of a sparse reconstruction: the points (in their colours, pale
// ones darkened to stand out on white) and each camera as a small pyramid
// that opens where it looks, projected orthographically. The view follows the
// scene: across the points' thinnest extent with the cameras' mean up at the
// top (a facade is seen from the front), or from above when that up direction
// is the thinnest one (a street) or the cameras look every way (a scan all
// round an object: the view shows their ring). The caption says
// which view it is, and a corner triad shows the model's X, Y and Z axes.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "colmap/sparse_model.h"

namespace geodesc::colmap {

// The orthographic view DrawModelView draws: picture right and up in model
// coordinates, right x up pointing at the viewer.
struct ModelView {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // the model point at `origin`
  Eigen::Vector3d right = Eigen::Vector3d::UnitX(), up = -Eigen::Vector3d::UnitY();
  cv::Point2d origin;        // pixel of `centre`
  double scale = 1;          // pixels per model unit
  double frustum_depth = 0;  // model units from a camera's centre to its pyramid's base
  bool from_above = false;   // a top view; else a side view

  cv::Point2d Pixel(const Eigen::Vector3d& x) const;
  Eigen::Vector3d Toward() const { return right.cross(up); }  // from the scene to the viewer
  // For the caption, e.g. "top view from the cameras' up side along (0.01, 0.99, -0.10)".
  std::string Describe() const;
};

// The view of `model` in a `size` x `size` picture (below the caption band).
ModelView ChooseModelView(const SparseModel& model, int size);

// `size` x `size` BGR image; `title` and the view's description are written
// at the top.
cv::Mat DrawModelView(const SparseModel& model, int size, const std::string& title);

}  // namespace geodesc::colmap
