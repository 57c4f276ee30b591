#include "reconstruction_flags.h"

#include <algorithm>

namespace geodesc::cli {

void DatabaseFlags::Add(CLI::App* cmd) {
  cmd->add_option("--pairs", pairs, "exhaustive | sequential:N | auto | FILE of 'name1 name2' lines")
      ->capture_default_str();
  cmd->add_option("--ratio", ratio,
                  "ratio test threshold (default: the GeoDesc model's calibrated ratio, 0.89 for a model "
                  "without one; 0.8 for the others)");
  cmd->add_flag("--no-ratio", no_ratio, "mutual nearest neighbours only (the paper's ETH setting)");
  cmd->add_option("--min-matches", min_matches, "drop pairs with fewer matches")->capture_default_str();
  cmd->add_flag("--single-camera", single_camera, "all images share one camera");
}

void DatabaseFlags::Apply(ColmapExportOptions* options, bool default_ratio) const {
  if (no_ratio) options->matching.ratio = 0;
  else if (ratio > 0) options->matching.ratio = ratio;
  else if (default_ratio) options->matching.ratio = DefaultMatchingRatio(options->extraction);
  options->pairs = pairs;
  options->single_camera = single_camera;
  options->min_matches = min_matches;
}

void ReconstructionFlags::Add(CLI::App* cmd, bool with_matching) {
  cmd->add_option("--verification-option", verification,
                  "a COLMAP geometric-verification option, SiftMatching.NAME=VALUE (repeatable; e.g. "
                  "SiftMatching.max_error=2)");
  cmd->add_option("--mapper-option", mapper,
                  "a COLMAP mapper option, Mapper.NAME=VALUE (repeatable; e.g. Mapper.tri_min_angle=1)");
  cmd->add_flag("--refine,!--no-refine", refine,
                "after mapping, colmap point_triangulator + bundle_adjuster on the largest model")
      ->capture_default_str();
  if (with_matching) guided.Add(cmd);
}

void GuidedFlags::Add(CLI::App* cmd) {
  cmd->add_flag("--guided,!--no-guided", enabled,
                "guided matching: each pair's fundamental matrix (RANSAC on its matches), then matching again "
                "among keypoints within --guided-band px of each other's epipolar lines")
      ->capture_default_str();
  cmd->add_option("--guided-band", band_px, "the epipolar band of --guided, pixels")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--guided-min-inlier-ratio", min_inlier_ratio,
                  "--guided only guides a pair whose fundamental matrix has at least this share of its matches as "
                  "inliers (0: every pair; COLMAP's SiftMatching.min_inlier_ratio is 0.25)")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--guided-estimator", estimator,
                  "the fundamental matrix of --guided: ransac (classic RANSAC, a 7-point sample's F) | usac "
                  "(OpenCV's USAC_ACCURATE, refitted to its inliers)")
      ->check(CLI::IsMember({"ransac", "usac"}))->capture_default_str();
}

GuidedMatchOptions GuidedFlags::ToOptions(int min_matches) const {
  GuidedMatchOptions o;
  o.max_epipolar_error_px = band_px;
  o.min_inlier_ratio = min_inlier_ratio;
  o.verification.method = estimator == "ransac" ? RansacMethod::kRansac : RansacMethod::kUsacAccurate;
  o.min_inliers = std::max(8, min_matches);
  o.Check();
  return o;
}

void ReconstructionFlags::ApplyMatching(ColmapExportOptions* options) const {
  options->guided = guided.enabled;
  options->guided_matching = guided.ToOptions(options->min_matches);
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
