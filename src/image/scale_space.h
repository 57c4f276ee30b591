// A Gaussian scale space laid out as SIFT's (OpenCV conventions), from which
// patches are cropped: sampling a keypoint's window from the level whose blur
// matches its scale is what keeps large windows free of aliasing.
//
// Level l has blur sigma_l = min_sigma * 2^(l / levels_per_octave) in image
// pixels (min_sigma = 0.8 is OpenCV SIFT's upsampled octave -1, layer 0) and is
// stored at a resolution of 1/step: step = 1 for sigma < 3.2 (octaves -1 and 0)
// and doubles every octave after that, as in SIFT (octave o >= 0 has step 2^o).
// Level pixel (i, j) is image pixel (i * step, j * step): decimation keeps every
// second pixel.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace geodesc {

struct ScaleSpaceOptions {
  double min_sigma = 0.8;      // blur of level 0, image pixels
  int levels_per_octave = 3;   // SIFT's nOctaveLayers
  double assumed_blur = 0.5;   // blur already present in the input image
  double base_sigma = 1.6;     // blur at which decimation starts (SIFT octave 0)
  void Check() const;
};

struct ScaleLevel {
  cv::Mat image;  // CV_32F, values 0..255
  double sigma;   // absolute blur in image pixels
  int step;       // image pixels per level pixel
};

class ScaleSpace {
 public:
  // Builds levels up to the first whose blur reaches `max_sigma` (or until the
  // image is smaller than 8 pixels). `gray` is CV_8U or CV_32F, one channel.
  ScaleSpace(const cv::Mat& gray, double max_sigma, const ScaleSpaceOptions& options = {});
  // Keeps only the levels from the one nearest to `min_sigma` up: the ones below
  // are still computed (each level is blurred from the one before, so the kept
  // levels are the same either way) but not stored. Keypoint budgets keep the
  // largest scales, so the full-resolution levels are often all unused, and on a
  // 24 MP image they are 96 MB each.
  ScaleSpace(const cv::Mat& gray, double min_sigma, double max_sigma, const ScaleSpaceOptions& options = {});

  // The kept levels; level(0) is the first kept one.
  int num_levels() const { return static_cast<int>(levels_.size()); }
  const ScaleLevel& level(int i) const { return levels_[static_cast<size_t>(i)]; }
  // The kept level whose blur is nearest to `sigma` in log scale (clamped).
  int NearestLevel(double sigma) const;
  int image_width() const { return width_; }
  int image_height() const { return height_; }

 private:
  // The level nearest to sigma in the whole chain, unclamped.
  int ChainLevel(double sigma) const;

  std::vector<ScaleLevel> levels_;
  int first_level_ = 0;  // chain index of levels_[0]
  ScaleSpaceOptions options_;
  int width_ = 0, height_ = 0;
};

}  // namespace geodesc
