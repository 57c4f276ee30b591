// The settings of affine view synthesis (describe/view_synthesis.h), apart so
// that ExtractionOptions can carry them without the matching headers.
#pragma once

#include <vector>

namespace geodesc {

struct ViewSynthesisOptions {
  std::vector<double> tilts = {1.4142135623730951, 2.0, 2.8284271247461903};
  double rotation_step_deg = 72.0;  // tilt t: rotations 0, s/t, 2 s/t, ... below 180 degrees
  int max_keypoints_per_view = 2048;  // the synthetic views' budget (the original keeps the extractor's)
  int min_inliers = 50;             // matching: synthesise only when the plain match verifies fewer (0: always)
  double duplicate_px = 2.0;        // matching: matches closer than this at both ends are one;
                                    // extraction: a view's keypoint this close to a kept one, at a similar scale, is dropped
  double duplicate_scale = 1.5;     // extraction: "similar scale" is a ratio below this
  void Check() const;
};

}  // namespace geodesc
