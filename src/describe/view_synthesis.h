// Matching across extreme viewpoint changes by affine view synthesis (ASIFT,
// Morel & Yu 2009; MODS, Mishkin et al. 2015).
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
#include "describe/view_synthesis_options.h"
#include "matching/pair_matcher.h"

namespace geodesc {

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

// The extra keypoints that the synthetic views add to `plain` (keypoints of
// `gray` in its own coordinates): for each view in turn, those of its
// keypoints (detected with `detector`, at most max_keypoints_per_view) that map
// into the image and are not within duplicate_px and a scale ratio of
// duplicate_scale of a keypoint kept before (the plain ones first), so that one
// physical point is described once. `in_view` receives them in their view's
// coordinates (for describing them there), `view_image` the index into
// `images` of the rendered view each came from. Used by FeatureExtractor when
// ExtractionOptions::view_synthesis is set.
struct ViewKeypoints {
  std::vector<cv::Mat> images;  // the rendered views (8-bit)
  Keypoints original;           // the added keypoints, in the original image
  Keypoints in_view;            // the same, in their views
  std::vector<int> view_image;  // per keypoint: its view in `images`
};
ViewKeypoints SynthesiseViewKeypoints(const cv::Mat& gray, const Keypoints& plain, const SiftDetectorOptions& detector,
                                      const ViewSynthesisOptions& options);

// Matches two 8-bit gray images: plain first (`extraction`, `matching`), then,
// if needed, with synthetic views. `matching.matching.ratio` applies within
// each pair of views.
ViewSynthesisResult MatchWithViewSynthesis(const cv::Mat& gray_a, const cv::Mat& gray_b,
                                           const ExtractionOptions& extraction, const PairMatchOptions& matching,
                                           const ViewSynthesisOptions& options);

}  // namespace geodesc
