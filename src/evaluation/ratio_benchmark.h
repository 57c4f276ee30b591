// Collects ratio-test samples (see ratio_study.h) on image pairs with ground
// truth: every Oxford sequence's img1 against img2..img6 (correct within
// `homography_px` under the true homography) and consecutive image pairs of
// Strecha scenes (correct within `epipolar_px` of the true epipolar lines);
// and synthetic pairs, each image against random warps of itself
// (evaluation/synthetic_pairs.h: correct within `homography_px`), and real
// pairs of SfM reconstructions (evaluation/sfm_pair_ground_truth.h: correct
// within `epipolar_px`); the last two let a model's ratio be calibrated on
// held-out training scenes rather than on eval/.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "evaluation/ratio_study.h"
#include "evaluation/synthetic_pairs.h"
#include "features/feature_set.h"
#include "util/progress.h"

namespace geodesc {

struct RatioBenchmarkOptions {
  std::string oxford_root;                 // empty: skip
  std::vector<std::string> strecha_scenes;  // folders with images/ and gt_dense_cameras/
  double homography_px = 3.0;
  double epipolar_px = 3.0;
  // Data set "synthetic": each of these images (scaled to at most
  // `synthetic_max_side`) against `synthetic_warps` warps of itself.
  std::vector<std::string> synthetic_images;
  int synthetic_warps = 2;
  int synthetic_max_side = 1024;
  uint64_t synthetic_seed = 1;
  SyntheticWarpOptions synthetic_warp;
  // Data sets "sfm <scene>": pairs of each reconstruction's registered images
  // (SelectSfmPairs: `sfm_pairs` of those sharing at least `sfm_min_shared`
  // points), read from `images_dir` at the size the model was made from.
  struct SfmScene {
    std::string name, images_dir, sparse_dir;
  };
  std::vector<SfmScene> sfm_scenes;
  int sfm_pairs = 30;
  int sfm_min_shared = 50;
};

// A data set's samples, and how many image pairs gave them (an SfM scene may
// have fewer pairs than `sfm_pairs` asks for).
struct RatioDataSet {
  std::vector<RatioSample> samples;
  int image_pairs = 0;
};

// Per data set: "oxford", each Strecha scene by folder name, "sfm <scene>", "synthetic".
using Describe = std::function<FeatureSet(const cv::Mat& gray)>;
std::map<std::string, RatioDataSet> CollectRatioBenchmark(const RatioBenchmarkOptions& options,
                                                          const Describe& describe,
                                                          const ProgressCallback& progress = nullptr);

}  // namespace geodesc
