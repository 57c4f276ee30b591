// The reconstruction path (`geodesc reconstruct`): photos -> features ->
// matching -> COLMAP database -> COLMAP verification and mapper -> a sparse
// model, with the defaults whose cameras are most accurate against ground truth
// on training scenes (the camera-accuracy study, docs/RECONSTRUCTION.md; never
// the evaluation scenes). The paper's protocol (reference keypoints,
// mutual nearest neighbours without a ratio test, COLMAP's defaults) stays
// what `eval sfm` runs by default and what PaperProtocol() gives.
#pragma once

#include <string>
#include <vector>

#include "colmap/pair_graph.h"
#include "colmap/reconstruct.h"
#include "pipeline/colmap_export.h"

namespace geodesc {

struct ReconstructionPathOptions {
  ColmapExportOptions export_options;
  colmap::ReconstructionOptions reconstruction;
  void Check() const;
};

// The study's best row: see ReconstructionPathDefaults() in the .cc for the values and why.
ReconstructionPathOptions ReconstructionPathDefaults();
// The paper's ETH protocol on the same path.
ReconstructionPathOptions PaperProtocol();

// One model the mapper wrote.
struct ReconstructedModel {
  std::string dir;
  std::vector<std::string> images;  // registered, sorted
  colmap::ModelStatistics statistics;
};

struct ReconstructionPathResult {
  ColmapExportResult features;  // what went into the database
  colmap::VerifiedPairGraph graph;  // after COLMAP's verification
  std::vector<ReconstructedModel> models;  // every model, most images first
  std::vector<std::string> unregistered;   // images in no model
  colmap::LargestModel model;   // the largest (refined) model; empty dir when mapping failed
  std::string failure;          // why no model was made; empty on success
  std::string picture;          // <out_dir>/model.png of the largest model, where drawn
  colmap::ReconstructionTimings timings;  // and the Mapper.min_model_size chosen from the graph
  std::string database, mapper_log;
  bool ok() const { return failure.empty(); }
};

// Writes <out_dir>/database.db (+ .pairs.txt), <out_dir>/sparse/ (the
// mapper's sub-models, refined/ and logs/) and <out_dir>/model.png.
// `out_dir` must not hold an earlier run's database or models unless
// `overwrite`, which removes them first. Throws Error on bad input (fewer
// than 2 images, a missing folder, an earlier run); a mapper that makes no
// model is not an exception: the result says why (failure) and what is known
// (the pair graph), for DescribeReconstructionPath.
ReconstructionPathResult RunReconstructionPath(const std::string& image_dir, const std::string& out_dir,
                                               const ReconstructionPathOptions& options, bool overwrite = false);

// The summary a user reads: every model with its images, the unregistered
// images, those without a verified partner and, where mapping failed, what to
// try. Lines without a trailing newline.
std::vector<std::string> DescribeReconstructionPath(const ReconstructionPathResult& result);

}  // namespace geodesc
