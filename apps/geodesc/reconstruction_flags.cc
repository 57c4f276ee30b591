#include "reconstruction_flags.h"

#include <algorithm>

namespace geodesc::cli {

namespace {

// --NAME and --no-NAME as two flags, the help saying which is the default
// (CLI11's own "--NAME,!--no-NAME" shows the negation's value, which reads as the default).
void AddOnOffFlag(CLI::App* cmd, const std::string& name, bool* value, const std::string& help) {
  cmd->add_flag_callback("--" + name, [value] { *value = true; },
                         help + " (default: " + (*value ? "on" : "off") + ")");
  cmd->add_flag_callback("--no-" + name, [value] { *value = false; }, "turn --" + name + " off");
}

}  // namespace

void DatabaseFlags::Add(CLI::App* cmd) {
  cmd->add_option("--pairs", pairs,
                  "which pairs to match: exhaustive (every pair) | sequential:N (each image with the next N, for "
                  "video) | auto (exhaustive up to 40 images, else sequential:12) | FILE of 'name1 name2' lines")
      ->capture_default_str();
  ratio.Add(cmd, "ratio test threshold (default: the GeoDesc model's calibrated ratio, 0.89 for a model without "
                 "one; 0.8 for the others; --no-ratio: mutual nearest neighbours only, the paper's ETH setting)");
  cmd->add_option("--min-matches", min_matches, "drop pairs with fewer matches")->capture_default_str();
  cmd->add_flag("--single-camera", single_camera, "all images share one camera");
}

void DatabaseFlags::Apply(ColmapExportOptions* options, bool default_ratio) const {
  options->matching.ratio =
      ratio.Resolve(default_ratio ? DefaultMatchingRatio(options->extraction) : options->matching.ratio);
  options->pairs = pairs;
  options->single_camera = single_camera;
  options->min_matches = min_matches;
}

void ReconstructionFlags::Add(CLI::App* cmd, bool with_matching) {
  cmd->add_option("--verification-option", verification,
                  "a COLMAP geometric-verification option, SiftMatching.NAME=VALUE (repeatable; e.g. "
                  "SiftMatching.max_error=4; reconstruct's defaults verify at SiftMatching.max_error=2, which a "
                  "given option of that name replaces)");
  cmd->add_option("--mapper-option", mapper,
                  "a COLMAP mapper option, Mapper.NAME=VALUE (repeatable; e.g. Mapper.tri_min_angle=1)");
  AddOnOffFlag(cmd, "refine", &refine,
               "after mapping, colmap point_triangulator + bundle_adjuster on the largest model");
  if (with_matching) pair_verification.Add(cmd);
}

void PairVerificationFlags::Add(CLI::App* cmd) {
  AddOnOffFlag(cmd, "pair-gate", &gate,
               "a pair's matches are kept only if its putative matches pass a two-view test: a fundamental matrix "
               "(--pair-gate-estimator) with at least --pair-gate-min-inliers inliers and "
               "--pair-gate-min-inlier-ratio of the matches as inliers; unrelated photos fail it");
  cmd->add_option("--pair-gate-min-inliers", gate_min_inliers,
                  "the pair gate's minimum inliers (COLMAP's SiftMatching.min_num_inliers is 15; chance gives "
                  "unrelated photos up to about 23)")
      ->check(CLI::Range(8, 100000))->capture_default_str();
  cmd->add_option("--pair-gate-min-inlier-ratio", gate_min_inlier_ratio,
                  "the pair gate's minimum share of inliers (COLMAP's SiftMatching.min_inlier_ratio)")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--pair-gate-estimator", gate_estimator,
                  "the pair gate's fundamental matrix: magsac (OpenCV's MAGSAC++) | usac (USAC_ACCURATE) | ransac "
                  "(classic RANSAC, a 7-point sample's F)")
      ->check(CLI::IsMember({"magsac", "usac", "ransac"}))->capture_default_str();
  AddOnOffFlag(cmd, "guided", &guided,
               "guided matching: on each pair that passes the pair gate, matching again among keypoints within "
               "--guided-band px of each other's epipolar lines under the gate's fundamental matrix");
  cmd->add_option("--guided-band", band_px, "the epipolar band of --guided, pixels")
      ->check(CLI::PositiveNumber)->capture_default_str();
}

PairVerificationOptions PairVerificationFlags::ToOptions() const {
  PairVerificationOptions o;
  o.gate.enabled = gate;
  o.gate.min_inlier_ratio = gate_min_inlier_ratio;
  o.gate.min_inliers = gate_min_inliers;
  o.gate.verification.method = ParseRansacMethod(gate_estimator);
  o.guided = guided;
  o.guided_matching.max_epipolar_error_px = band_px;
  o.Check();
  return o;
}

void ReconstructionFlags::ApplyMatching(ColmapExportOptions* options) const {
  options->verification = pair_verification.ToOptions();
}

colmap::ReconstructionOptions ReconstructionFlags::ToOptions(const colmap::ReconstructionOptions& defaults) const {
  colmap::ReconstructionOptions o = defaults;
  colmap::ColmapOptionList given_verification, given_mapper;
  for (const std::string& v : verification) given_verification.push_back(colmap::ParseColmapOption(v));
  for (const std::string& m : mapper) given_mapper.push_back(colmap::ParseColmapOption(m));
  o.verification = colmap::MergedColmapOptions(defaults.verification, given_verification);
  o.mapper = colmap::MergedColmapOptions(defaults.mapper, given_mapper);
  o.refine = refine;
  o.Check();
  return o;
}

}  // namespace geodesc::cli
