// Image pairs with a known homography made from any photograph: the image and
// a warp of it (rotation, scale, a perspective tilt of the corners, gain,
// offset and noise). For calibrations that must not see the evaluation data:
// `eval ratio --synthetic` measures the ratio criterion on warps of the
// training scenes' images (held-out scenes of the model), so that the ratio a
// model file carries (its card's matching_ratio) is not tuned on eval/.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <random>

namespace geodesc {

struct SyntheticWarpOptions {
  double max_rotation_deg = 30;    // in-plane rotation U(-r, r) about the centre
  double max_scale_log2 = 0.5;     // scale 2^U(-s, s) about the centre
  double max_corner_shift = 0.08;  // each corner then moves by U(-c, c) x the shorter side (perspective)
  double max_gain = 0.2;           // intensity x (1 + U(-g, g))
  double max_offset = 15;          // intensity + U(-o, o) grey levels
  double noise_sigma = 2;          // additive Gaussian noise, grey levels
  void Check() const;
};

// 3 x 3 CV_64F, H(2,2) = 1, mapping pixels of an image of `size` onto its warp.
cv::Mat RandomHomography(cv::Size size, const SyntheticWarpOptions& options, std::mt19937_64* rng);

struct SyntheticPair {
  cv::Mat a, b;  // 8-bit grayscale, the same size; b = warp of a (outside a: black)
  cv::Mat H;     // a -> b, 3 x 3 CV_64F
};

// `gray`: 8-bit one channel, at least 32 x 32. Same seed, same pair.
SyntheticPair MakeSyntheticPair(const cv::Mat& gray, const SyntheticWarpOptions& options, uint64_t seed);

// `gray` scaled down (INTER_AREA) so that its longer side is at most `max_side`
// (returned as it is when already small enough, or for max_side <= 0).
cv::Mat LimitImageSide(const cv::Mat& gray, int max_side);

}  // namespace geodesc
