// Collects ratio-test samples (see ratio_study.h) on image pairs with ground
// truth: every Oxford sequence's img1 against img2..img6 (correct within
// `homography_px` under the true homography) and consecutive image pairs of
// Strecha scenes (correct within `epipolar_px` of the true epipolar lines).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "evaluation/ratio_study.h"
#include "features/feature_set.h"
#include "util/progress.h"

namespace geodesc {

struct RatioBenchmarkOptions {
  std::string oxford_root;                 // empty: skip
  std::vector<std::string> strecha_scenes;  // folders with images/ and gt_dense_cameras/
  double homography_px = 3.0;
  double epipolar_px = 3.0;
};

// Samples per data set ("oxford", and each Strecha scene by folder name).
using Describe = std::function<FeatureSet(const std::string& image_path)>;
std::map<std::string, std::vector<RatioSample>> CollectRatioBenchmark(const RatioBenchmarkOptions& options,
                                                                      const Describe& describe,
                                                                      const ProgressCallback& progress = nullptr);

}  // namespace geodesc
