// The three tasks of the HPatches benchmark, computed as the official Python
// hpatches-benchmark (utils/tasks.py, utils/results.py) does:
//  * verification: is a pair of patches the same point? Positives and
//    negatives drawn at random, negatives from the same sequence (intra) or
//    another one (inter); AP of the imbalanced protocol (all negatives, 0.2
//    positives per negative) and ROC AUC of the balanced one, per level.
//  * matching: for each sequence, level and target image, the nearest
//    neighbour of every ref patch among the target's patches; AP of the
//    ranking by -distance, with all patches as positives; mean over the 5
//    targets and the sequences, per level and for viewpoint / illumination.
//  * retrieval: a ref patch queries a pool of its 5 positives (the level's
//    targets) and distractors (ref patches of other sequences); AP per pool size.
// The official benchmark reads its verification pairs and retrieval queries /
// distractors from files generated once with numpy's RNG (seed 42) on the
// release; we draw the same kinds and numbers of samples with our own seeded
// RNG on whatever data we are given (see docs/HPATCHES.md for what differs).
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "evaluation/hpatches_dataset.h"
#include "util/progress.h"

namespace geodesc {

struct HPatchesTaskOptions {
  size_t verification_pairs = 1000000;  // positives = intra negatives = inter negatives
  double imbalance = 0.2;               // positives per negative in the imbalanced AP
  size_t retrieval_queries = 5000;
  size_t retrieval_distractors = 20000;
  std::vector<size_t> pool_sizes = {100, 500, 1000, 5000, 10000, 15000, 20000};
  double min_patch_std = 10.0;  // retrieval uses only ref patches whose pixel std exceeds this
  uint64_t seed = 42;
  void Check() const;
};

// One test sequence, described: 16 matrices (HPatchesImageTypes() order), one
// CV_32F row per patch, and the pixel standard deviation of each ref patch.
struct HPatchesDescribed {
  std::string name;
  std::vector<cv::Mat> descriptors;
  std::vector<float> ref_patch_std;
  bool illumination() const { return name.rfind("i_", 0) == 0; }
};

// Population std of each ref patch's pixels (numpy's np.std).
std::vector<float> RefPatchStd(const HPatchesSequence& sequence);

nlohmann::json EvaluateVerification(const std::vector<HPatchesDescribed>& seqs, const HPatchesTaskOptions& options);
nlohmann::json EvaluateMatching(const std::vector<HPatchesDescribed>& seqs);
nlohmann::json EvaluateRetrieval(const std::vector<HPatchesDescribed>& seqs, const HPatchesTaskOptions& options);

// All three, plus "mean": the figures papers report (verification: mean of the
// six imbalanced APs; matching: mean of the viewpoint and illumination means;
// retrieval: mean over levels of the mean over pool sizes). Values in [0, 1].
// Needs at least two sequences (inter negatives and distractors come from others).
nlohmann::json EvaluateHPatches(const std::vector<HPatchesDescribed>& seqs, const HPatchesTaskOptions& options,
                                const ProgressCallback& progress = nullptr);

}  // namespace geodesc
