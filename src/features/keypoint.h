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
};

using Keypoints = std::vector<Keypoint>;

}  // namespace geodesc
