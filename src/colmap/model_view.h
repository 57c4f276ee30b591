// A picture of a sparse reconstruction: the points (in their colours) and the
// camera centres (red), projected orthographically onto the two principal
// directions of the points, so a facade is seen from the front and a scene
// scanned around is seen from above.
#pragma once

#include <opencv2/core.hpp>

#include "colmap/sparse_model.h"

namespace geodesc::colmap {

// `size` x `size` BGR image; `title` is written in the top-left corner.
cv::Mat DrawModelView(const SparseModel& model, int size, const std::string& title);

}  // namespace geodesc::colmap
