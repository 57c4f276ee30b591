// Training match sets from photographs and random homography warps of them
// (`geodesc prepare-warps`), with the correspondences given by the homography
// instead of by SIFT matching.
//
// Why: every positive of an SfM scene is a pair of keypoints that SIFT matching
// found and geometric verification kept (directly or along a track), so the
// model never trains on the correspondences SIFT misses, which are the ones a
// learned descriptor is for. Here a keypoint detected independently in the warp
// is a positive when the homography carries the photo's keypoint onto it (in
// position, scale and orientation), whatever the SIFT descriptors say.
//
// The result is an ordinary SceneDataset (one image pair per photo and warp),
// so the trainer takes it beside the SfM scenes as it is. Its plane is the
// photo: a photo patch's plane Jacobian is the identity, a warp patch's H's
// Jacobian at the photo keypoint.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "dataset/scene_dataset.h"
#include "evaluation/synthetic_pairs.h"
#include "features/keypoint.h"
#include "features/patch_sampler.h"
#include "features/sift_detector.h"
#include "util/progress.h"

namespace geodesc {

struct WarpCorrespondenceOptions {
  double max_distance_px = 1.5;     // keypoint b within this of H(a), in b's pixels
  double max_scale_log2 = 0.25;     // |log2(scale_b / (scale_a x the local scale of H at a))|
  double max_orientation_deg = 15;  // orientation_b against a's orientation carried by H
  double window_k = kReferenceWindowK;  // patches must lie inside both images (k sigma square)
  double sigma_tilt_deg = 15;       // s_patch = exp(-tilt^2 / (2 s^2)): the paper's sigma_1
  void Check() const;
};

struct WarpCorrespondence {
  uint32_t a = 0, b = 0;  // keypoint indices
  float s_patch = 1;      // from the tilt of H at a (its Jacobian's singular values: cos tilt = s2 / s1)
};

// The local affine map of H at (x, y): 2 x 2, row-major [a b; c d].
cv::Matx22d HomographyJacobian(const cv::Mat& H, double x, double y);

// One-to-one correspondences between keypoints of an image (size_a) and of its
// warp by H (size_b): each keypoint of a to the nearest keypoint of b that
// passes the position, scale and orientation tests, each b used once (the
// nearest a keeps it). Pairs whose patch square would leave either image (the
// warp's black outside) are left out.
std::vector<WarpCorrespondence> WarpCorrespondences(const Keypoints& a, cv::Size size_a, const Keypoints& b,
                                                    cv::Size size_b, const cv::Mat& H,
                                                    const WarpCorrespondenceOptions& options);

struct WarpPairsOptions {
  std::vector<std::string> images;  // the photographs (training data, never eval/)
  std::string name = "warps";       // the scene name recorded in the dataset
  int warps_per_image = 2;
  int max_side = 1024;              // photos scaled down to this longer side first
  uint64_t seed = 1;
  // Stronger perspective than `eval ratio --synthetic`'s default (0.08): the
  // positives are meant to be hard.
  SyntheticWarpOptions warp = [] {
    SyntheticWarpOptions w;
    w.max_corner_shift = 0.2;
    return w;
  }();
  WarpCorrespondenceOptions correspondence;
  SiftDetectorOptions detector;
  double level_blur = 1.0;          // PatchSamplerOptions::level_blur
  size_t min_pair_matches = 64;     // a warp with fewer correspondences is left out (a match set's size)
  // A random subset of a warp's correspondences when it has more (a photo gives
  // thousands; the trainer draws 64 a set, and an SfM pair has a few hundred).
  size_t max_pair_matches = 256;
  double max_image_similarity = 0.85;  // pairs above it are marked too_similar, as prepare does
  int crop_size = 96;               // wide crops, as PrepareOptions::crop_size (0: none)
  double crop_span = 1.4142135623730951;
  void Check() const;
};

struct WarpPairs {
  SceneDataset dataset;          // images: each photo's file name, then "<name>#warpN"; no patches array
  std::vector<uint8_t> pixels;   // records.size() x 32 x 32
  std::vector<uint8_t> crops;    // records.size() x crop_size^2
  nlohmann::json summary;
};

// Throws Error on an unreadable image or invalid options.
WarpPairs MakeWarpPairs(const WarpPairsOptions& options, const ProgressCallback& progress = nullptr);

// `dir`/index.bin, patches.bin and crops.bin, match_sets.png, and summary.json last (each
// written atomically: with summary.json present the dataset is complete).
// Throws Error when there is no image pair to write.
void WriteWarpPairs(const WarpPairs& pairs, const std::string& dir);

}  // namespace geodesc
