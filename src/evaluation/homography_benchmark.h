// Pairwise image matching on sequences with ground-truth homographies (paper
// §4.2, Heinly et al. 2012): img1 against img2..img6 of each Oxford sequence,
// mutual nearest neighbours without ratio test.
//   matching score = #correct matches / #features of img1 inside img N's frame
//   recall         = #correct matches / #true matches
// A match is correct when H maps its img1 keypoint within `threshold_px` of its
// imgN keypoint; the true matches are the most a one-to-one matching can get
// right: the smaller of the number of img1 keypoints whose projection has an
// imgN keypoint within the threshold and the number of imgN keypoints with such
// a projection.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "features/feature_set.h"
#include "util/progress.h"

namespace geodesc {

struct HomographyPairResult {
  std::string sequence;
  int target = 0;  // N of imgN
  size_t features = 0, putative = 0, correct = 0, true_matches = 0;
  double matching_score = 0, recall = 0;
};

struct HomographyBenchmarkOptions {
  double threshold_px = 3.0;
  float ratio = 0.0f;  // 0: none (the paper's protocol)
  bool mutual = true;
};

// The change type of an Oxford sequence (blur, JPEG, exposure, viewpoint, zoom+rotation).
std::string OxfordChangeType(const std::string& sequence);

// The sequence folders (names, sorted) under `root`: those holding img1.png.
std::vector<std::string> ListOxfordSequences(const std::string& root);

// `describe(image_path)` returns the features of one image (any descriptor).
std::vector<HomographyPairResult> RunHomographyBenchmark(
    const std::string& root, const std::function<FeatureSet(const std::string&)>& describe,
    const HomographyBenchmarkOptions& options, const ProgressCallback& progress = nullptr);

// Per sequence, per change type and overall means, as JSON.
nlohmann::json SummarizeHomographyBenchmark(const std::vector<HomographyPairResult>& results);

}  // namespace geodesc
