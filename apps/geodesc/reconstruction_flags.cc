#include "reconstruction_flags.h"

#include <algorithm>

namespace geodesc::cli {

void ReconstructionFlags::Add(CLI::App* cmd, bool with_matching) {
  cmd->add_option("--verification-option", verification,
                  "a COLMAP geometric-verification option, SiftMatching.NAME=VALUE (repeatable; e.g. "
                  "SiftMatching.max_error=2)");
  cmd->add_option("--mapper-option", mapper,
                  "a COLMAP mapper option, Mapper.NAME=VALUE (repeatable; e.g. Mapper.tri_min_angle=1)");
  cmd->add_flag("--refine,!--no-refine", refine,
                "after mapping, colmap point_triangulator + bundle_adjuster on the largest model")
      ->capture_default_str();
  if (!with_matching) return;
  cmd->add_flag("--guided,!--no-guided", guided,
                "guided matching: each pair's fundamental matrix (RANSAC on its matches), then matching again "
                "among keypoints within --guided-band px of each other's epipolar lines")
      ->capture_default_str();
  cmd->add_option("--guided-band", guided_band_px, "the epipolar band of --guided, pixels")
      ->check(CLI::PositiveNumber)->capture_default_str();
}

void ReconstructionFlags::ApplyMatching(ColmapExportOptions* options) const {
  options->guided = guided;
  options->guided_matching.max_epipolar_error_px = guided_band_px;
  options->guided_matching.min_inliers = std::max(8, options->min_matches);
  options->guided_matching.Check();
}

colmap::ReconstructionOptions ReconstructionFlags::ToOptions() const {
  colmap::ReconstructionOptions o;
  for (const std::string& v : verification) o.verification.push_back(colmap::ParseColmapOption(v));
  for (const std::string& m : mapper) o.mapper.push_back(colmap::ParseColmapOption(m));
  o.refine = refine;
  o.Check();
  return o;
}

}  // namespace geodesc::cli
