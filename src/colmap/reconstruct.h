// From a database with raw matches to a sparse model: COLMAP's geometric
// verification of the listed pairs (matches_importer), its incremental
// mapper, and the largest of the sub-models it writes. What colmap-export
// --reconstruct and colmap-merge --reconstruct run.
#pragma once

#include <string>

#include "colmap/model_statistics.h"

namespace geodesc::colmap {

// Writes the mapper's sub-models (and logs/) under `out_dir`; throws Error
// naming the log if COLMAP fails or reconstructs nothing.
LargestModel ReconstructFromDatabase(const std::string& database, const std::string& pairs_path,
                                     const std::string& image_dir, const std::string& out_dir);

// "reconstruction DIR: r/n images registered, P points, ..." (one line).
std::string DescribeReconstruction(const LargestModel& model, size_t images);

}  // namespace geodesc::colmap
