// From a database with raw matches to a sparse model: COLMAP's geometric
// verification of the listed pairs (matches_importer), its incremental
// mapper, the largest of the sub-models it writes and, optionally, a
// refinement of that model. What colmap-export --reconstruct, colmap-merge
// --reconstruct and eval sfm run.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "colmap/model_statistics.h"

namespace geodesc::colmap {

// COLMAP options passed through, each a name without the leading "--" and a
// value: {"SiftMatching.max_error", "4"}, {"Mapper.tri_min_angle", "1"}.
using ColmapOptionList = std::vector<std::pair<std::string, std::string>>;

// "Section.name=value" -> {"Section.name", "value"}; throws Error on anything else.
std::pair<std::string, std::string> ParseColmapOption(const std::string& text);
// Throws Error unless every option is `section`.name with a value without whitespace.
void CheckColmapOptions(const ColmapOptionList& options, const std::string& section);
// `defaults` with each of `given` replacing the option of its name, or added
// after them: a user's option wins over a default without dropping the others.
ColmapOptionList MergedColmapOptions(const ColmapOptionList& defaults, const ColmapOptionList& given);

struct ReconstructionOptions {
  // Geometric verification (matches_importer, or COLMAP's own matcher in the
  // baseline): SiftMatching.* options.
  ColmapOptionList verification;
  ColmapOptionList mapper;  // Mapper.* options of `colmap mapper`
  // After mapping: `colmap point_triangulator` on the largest model
  // (re-triangulates every verified match with the model's poses, merging and
  // completing tracks) then `colmap bundle_adjuster`, into <out>/refined.
  bool refine = false;
  // Mapper.min_model_size from the verified pair graph after verification
  // (MinModelSizeFor, colmap/pair_graph.h), unless `mapper` sets it: every
  // group of 3 or more photos keeps its model beside larger ones.
  bool keep_small_models = false;
  void Check() const;
};

struct ReconstructionTimings {
  double verification = 0, mapping = 0, refinement = 0;  // seconds
  int min_model_size = 0;  // the Mapper.min_model_size keep_small_models chose (0: none)
};

// Writes the mapper's sub-models (and logs/) under `out_dir`; throws Error
// naming the log if COLMAP fails or reconstructs nothing. An empty
// `pairs_path` skips verification (the database has two_view_geometries already).
LargestModel ReconstructFromDatabase(const std::string& database, const std::string& pairs_path,
                                     const std::string& image_dir, const std::string& out_dir,
                                     const ReconstructionOptions& options = {},
                                     ReconstructionTimings* timings = nullptr);

// The options as COLMAP command-line words: {"--SiftMatching.max_error", "4", ...}.
std::vector<std::string> ColmapArgs(const ColmapOptionList& options);

// "reconstruction DIR: r/n images registered, P points, ..." (one line).
std::string DescribeReconstruction(const LargestModel& model, size_t images);

}  // namespace geodesc::colmap
