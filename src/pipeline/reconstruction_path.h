// The reconstruction path (`geodesc reconstruct`): photos -> features ->
// matching -> COLMAP database -> COLMAP verification and mapper -> a sparse
// model, with the defaults that reconstruct best (the reconstruction study,
// docs/RESULTS.md "Reconstruction path": its best row on the selection scene,
// never the evaluation scenes). The paper's protocol (reference keypoints,
// mutual nearest neighbours without a ratio test, COLMAP's defaults) stays
// what `eval sfm` runs by default and what PaperProtocol() gives.
#pragma once

#include <string>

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

struct ReconstructionPathResult {
  ColmapExportResult features;  // what went into the database
  colmap::LargestModel model;   // the largest (refined) model
  colmap::ReconstructionTimings timings;
  std::string database;
};

// Writes <out_dir>/database.db (+ .pairs.txt) and <out_dir>/sparse/ (the
// mapper's sub-models, and refined/). `out_dir` must not hold an earlier
// run's database or models unless `overwrite`, which removes them first.
ReconstructionPathResult RunReconstructionPath(const std::string& image_dir, const std::string& out_dir,
                                               const ReconstructionPathOptions& options, bool overwrite = false);

}  // namespace geodesc
