// Extraction of many images with the stages overlapped: while the network
// describes image i (in the calling thread, on all cores), a worker thread
// loads, detects and crops image i+1. The results are identical to calling
// Extract() on each image in turn: the same functions run on the same inputs,
// only their order in time changes.
#pragma once

#include <functional>
#include <opencv2/core.hpp>

#include "describe/feature_extractor.h"

namespace geodesc {

// Wall times of one ExtractPipelined call and the sums of its stages, seconds.
struct PipelineTimings {
  double wall = 0;
  double load = 0;  // inside the worker, overlapped
  ExtractionTimings stages;  // summed over the images
  double sink = 0;  // the caller's callback, in the calling thread
};

// load(i) returns image i (8-bit gray; it runs on the worker thread), sink(i, f)
// receives its features in order 0, 1, ... on the calling thread. An exception
// from either stops the pipeline and is rethrown here.
PipelineTimings ExtractPipelined(FeatureExtractor& extractor, size_t count,
                                 const std::function<cv::Mat(size_t)>& load,
                                 const std::function<void(size_t, FeatureSet&&)>& sink);

}  // namespace geodesc
