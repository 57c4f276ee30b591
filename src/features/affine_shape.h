// Affine shape adaptation (Baumberg 2000; Mikolajczyk & Schmid 2004), the
// estimate_affine_shape option of COLMAP's SIFT: each keypoint's circular
// region is iteratively deformed into the ellipse on which the second moment
// matrix of the image gradients is isotropic. A patch cut on that ellipse
// (features/patch_sampler.h) is normalised for the local affine distortion of
// a viewpoint change, not only for scale and rotation: what a patch descriptor
// wants on wide baselines.
//
// Each iteration samples a window of the keypoint's current frame, blurs it to
// the derivative scale (the keypoint's sigma) in that frame, takes the
// Gaussian-weighted second moment matrix M of the window's gradients, and maps
// the frame through M^-1/2. It stops when M's eigenvalue ratio passes
// `convergence`. A keypoint that does not converge, whose ellipse grows more
// anisotropic than `max_axis_ratio`, or whose window is flat keeps its
// circular (similarity) frame: an uncertain shape is worse than none. The
// windows come from a scale-space level of a quarter of the keypoint's sigma,
// whose isotropic image blur makes shapes a little rounder than they are (an
// elliptic blob of axis ratio 3 reads as 2.75).
#pragma once

#include <opencv2/core.hpp>

#include "features/keypoint.h"

namespace geodesc {

class ScaleSpace;

struct AffineShapeOptions {
  int max_iterations = 16;
  // Converged when the smaller eigenvalue of M is at least this share of the larger.
  double convergence = 0.99;
  // Largest ratio of the ellipse's axes kept (COLMAP / VLFeat cap anisotropy too).
  double max_axis_ratio = 4;
  // Integration scale (the Gaussian weight of M) in keypoint sigmas; the window
  // reaches three of them.
  double integration_sigma = 2;
  int window = 40;  // samples across the window
  // Re-measure each adapted keypoint's orientation in its normalised frame, as
  // SIFT does in the image (the detector's orientation, from a circular window,
  // is not affine covariant); false keeps the detector's direction.
  bool normalised_orientation = true;
  void Check() const;
};

struct AffineShapeStats {
  size_t converged = 0;      // keypoints with an estimated (possibly circular) shape
  size_t not_converged = 0;  // kept circular: no convergence in max_iterations
  size_t too_anisotropic = 0;
  size_t flat = 0;           // kept circular: no gradient in the window
};

// The windows are read from the scale-space level of this blur, in keypoint
// sigmas (the rest of the derivative scale is applied in the window's frame).
constexpr double kAffineShapeLevelBlur = 0.25;

// Sets each keypoint's shape (Keypoint::shape_*) and, for the adapted ones with
// `normalised_orientation`, its orientation; positions and scales are kept. `scale_space` must span the blurs from
// kAffineShapeLevelBlur times the smallest keypoint scale to the largest.
AffineShapeStats EstimateAffineShapes(const ScaleSpace& scale_space, const AffineShapeOptions& options,
                                      Keypoints* keypoints);

// The same on an 8-bit or float grayscale image (builds the scale space).
AffineShapeStats EstimateAffineShapes(const cv::Mat& gray, const AffineShapeOptions& options, Keypoints* keypoints);

// The ratio of the long to the short axis of a keypoint's ellipse (1: circular).
double AxisRatio(const Keypoint& kp);

}  // namespace geodesc
