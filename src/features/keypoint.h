// A detected interest point. Coordinates follow OpenCV: pixel (0, 0) is the
// centre of the top-left pixel. (COLMAP puts that centre at (0.5, 0.5); the
// COLMAP writer converts.)
#pragma once

#include <cstdint>
#include <vector>

namespace geodesc {

struct Keypoint {
  float x = 0;            // column, pixels
  float y = 0;            // row, pixels
  float scale = 1;        // Gaussian sigma in image pixels (OpenCV KeyPoint::size / 2)
  float orientation = 0;  // radians; OpenCV KeyPoint::angle in radians (image axes, y down)
  float response = 0;     // detector response
  // OpenCV's packed SIFT octave word (octave | layer << 8 | offset << 16; octave
  // -1 is the upsampled one). 0 for keypoints from elsewhere: see SiftOctave().
  int32_t octave = 0;
  // The affine shape (features/affine_shape.h): a symmetric 2x2 matrix
  // [[shape_xx, shape_xy], [shape_xy, shape_yy]] of determinant 1 that maps the
  // keypoint's circular region onto its ellipse in the image. The identity is
  // the similarity frame of the paper; the patch sampler follows any other.
  float shape_xx = 1, shape_xy = 0, shape_yy = 1;
  bool HasAffineShape() const { return shape_xx != 1 || shape_xy != 0 || shape_yy != 1; }
};

using Keypoints = std::vector<Keypoint>;

}  // namespace geodesc
