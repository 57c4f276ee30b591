// Matching across extreme viewpoint changes by affine view synthesis (ASIFT,
// Morel & Yu 2009; MODS, Mishkin et al. 2015), issue 25 part 1.
//
// Each image is warped by simulated camera tilts t (a compression by 1/t along
// one axis, after an anti-aliasing blur of 0.8 sqrt(t^2 - 1) px along it) at
// in-plane rotations spaced by `rotation_step_deg` / t; keypoints are detected
// and described in every view (the original included) and mapped back into
// the original image. Views are matched pair by pair (mutual nearest neighbour
// + ratio within each pair of views, so that the same point seen in several
// views is not its own second neighbour), the matches are united, duplicates
// merged, and the union is verified geometrically once.
//
// MODS-style: the plain match runs first, and the views are synthesised only
// when it verifies fewer than `min_inliers` matches.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "describe/feature_extractor.h"
#include "matching/pair_matcher.h"

namespace geodesc {

struct ViewSynthesisOptions {
  std::vector<double> tilts = {1.4142135623730951, 2.0, 2.8284271247461903};
  double rotation_step_deg = 72.0;  // tilt t: rotations 0, s/t, 2 s/t, ... below 180 degrees
  int max_keypoints_per_view = 2048;  // the synthetic views' budget (the original keeps the extractor's)
  int min_inliers = 50;             // synthesise only when the plain match verifies fewer (0: always)
  double duplicate_px = 2.0;        // matches closer than this at both ends are one
  void Check() const;
};

struct SyntheticView {
  double tilt = 1, rotation_deg = 0;
  cv::Matx23d to_view = cv::Matx23d(1, 0, 0, 0, 1, 0);  // original pixel -> view pixel (set by RenderView)
};

// The synthetic views of `options` (not the original), tilt by tilt.
std::vector<SyntheticView> PlanViews(const ViewSynthesisOptions& options);

// The view's image of `gray` (8-bit); sets view->to_view. The rotated canvas
// holds the whole image; outside it, the image is mirrored (keypoints there
// map outside the original and are dropped by MapToOriginal).
cv::Mat RenderView(const cv::Mat& gray, SyntheticView* view);

// Keypoints of a view in the original image's coordinates (position through
// the inverse warp, orientation of the warped direction, scale times the
// inverse warp's mean stretch); those that fall outside a `width` x `height`
// image are dropped. `kept` (optional) receives the indices of those kept.
Keypoints MapToOriginal(const Keypoints& view_keypoints, const cv::Matx23d& to_view, int width, int height,
                        std::vector<int>* kept = nullptr);

struct ViewSynthesisResult {
  FeatureSet a, b;                 // the union of all views' features (original coordinates)
  std::vector<Match> putative;     // indices into a and b
  VerificationResult verification;
  bool synthesised = false;        // false: the plain match had enough inliers
  size_t plain_inliers = 0;
  size_t views_a = 1, views_b = 1;
  double seconds_plain = 0, seconds_views = 0;
};

// Matches two 8-bit gray images: plain first (`extraction`, `matching`), then,
// if needed, with synthetic views. `matching.matching.ratio` applies within
// each pair of views.
ViewSynthesisResult MatchWithViewSynthesis(const cv::Mat& gray_a, const cv::Mat& gray_b,
                                           const ExtractionOptions& extraction, const PairMatchOptions& matching,
                                           const ViewSynthesisOptions& options);

}  // namespace geodesc
