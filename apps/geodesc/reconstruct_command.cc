// geodesc reconstruct: the main job, photos -> sparse model, with the
// reconstruction path's defaults (pipeline/reconstruction_path.h).
#include <cstdio>

#include "commands.h"
#include "extraction_flags.h"
#include "pipeline/reconstruction_path.h"
#include "reconstruction_flags.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {

void RegisterReconstruct(CLI::App& app) {
  struct Args {
    ExtractionFlags flags;
    DatabaseFlags database_flags;
    ReconstructionFlags reconstruction;
    std::string images, out;
    bool overwrite = false, paper = false;
  };
  auto args = std::make_shared<Args>();
  // The defaults the flags show are the reconstruction path's.
  const ReconstructionPathOptions defaults = ReconstructionPathDefaults();
  args->flags.contrast_threshold = defaults.export_options.extraction.detector.contrast_threshold;
  args->flags.max_keypoints = defaults.export_options.extraction.detector.max_keypoints;
  args->flags.frames = FrameMethodName(defaults.export_options.extraction.frames.method);
  args->reconstruction.pair_verification.gate = defaults.export_options.verification.gate.enabled;
  args->reconstruction.pair_verification.guided = defaults.export_options.verification.guided;
  args->reconstruction.refine = defaults.reconstruction.refine;
  CLI::App* cmd = app.add_subcommand(
      "reconstruct", "Photos to a sparse 3D model: features, matching, COLMAP verification and mapper, with the "
                     "defaults that reconstruct best (docs/RESULTS.md, Reconstruction path)");
  args->flags.Add(cmd, false);
  args->reconstruction.Add(cmd);
  cmd->add_option("--images", args->images, "image directory")->required();
  cmd->add_option("--out", args->out,
                  "output folder: database.db, sparse/ (the mapper's models N, refined/ with --refine, logs/), "
                  "model.png (the largest model)")->required();
  args->database_flags.Add(cmd);
  cmd->add_flag("--paper-protocol", args->paper,
                "the paper's ETH protocol instead of the defaults: reference keypoints (contrast 0.0067, 8,192 by "
                "scale), mutual nearest neighbours without a ratio test, no pair gate, no guided matching, no refinement "
                "(flags given explicitly still apply)");
  cmd->add_flag("--overwrite", args->overwrite, "replace the database and models of an earlier run in --out");
  cmd->callback([args, cmd] {
    ReconstructionPathOptions o = args->paper ? PaperProtocol() : ReconstructionPathDefaults();
    ExtractionFlags flags = args->flags;
    ReconstructionFlags reconstruction = args->reconstruction;
    if (args->paper) {  // the paper's values, except where a flag was given
      const SiftDetectorOptions reference;
      if (!cmd->count("--contrast-threshold")) flags.contrast_threshold = reference.contrast_threshold;
      if (!cmd->count("--max-keypoints")) flags.max_keypoints = reference.max_keypoints;
      if (!cmd->count("--guided") && !cmd->count("--no-guided")) reconstruction.pair_verification.guided = false;
      if (!cmd->count("--pair-gate") && !cmd->count("--no-pair-gate")) reconstruction.pair_verification.gate = false;
      if (!cmd->count("--refine") && !cmd->count("--no-refine")) reconstruction.refine = false;
    }
    o.export_options.extraction = flags.ToOptions();
    o.export_options.extraction.quantize = false;
    args->database_flags.Apply(&o.export_options, !args->paper);  // the paper's protocol has no ratio test
    o.export_options.matching.neighbour_search = flags.MatchingSearch();
    reconstruction.ApplyMatching(&o.export_options);
    o.reconstruction = reconstruction.ToOptions(o.reconstruction);
    ProgressBar extract_bar("extract"), match_bar("match  ");
    o.export_options.extract_progress = extract_bar.callback();
    o.export_options.match_progress = [&](size_t d, size_t t) { extract_bar.Finish(); match_bar.Update(d, t); };
    const PairVerificationOptions& pv = o.export_options.verification;
    char ratio[16] = "off";
    if (o.export_options.matching.ratio > 0) std::snprintf(ratio, sizeof(ratio), "%.3f", o.export_options.matching.ratio);
    std::string max_error = "4";  // COLMAP's own SiftMatching.max_error
    for (const auto& [name, value] : o.reconstruction.verification)
      if (name == "SiftMatching.max_error") max_error = value;
    std::fprintf(stderr, "reconstruct: %s, ratio %s, pair gate %s, %s matching, verification at %s px, %s\n",
                 args->paper ? "the paper's protocol" : "the reconstruction path's defaults", ratio,
                 pv.gate.enabled ? "on" : "off", pv.guided ? "guided" : "plain", max_error.c_str(),
                 o.reconstruction.refine ? "refined" : "not refined");
    const ReconstructionPathResult r = RunReconstructionPath(args->images, args->out, o, args->overwrite);
    match_bar.Finish();
    std::printf("database %s: %zu images, %zu keypoints, %zu/%zu pairs matched, %zu refused by the pair gate, %zu "
                "matches (extraction %.1f s, matching %.1f s)\n",
                r.database.c_str(), r.features.images.size(), r.features.keypoints, r.features.pairs_written,
                r.features.pairs_tried, r.features.pairs_gated_out, r.features.matches, r.features.extract_seconds,
                r.features.match_seconds);
    for (const std::string& line : DescribeReconstructionPath(r)) std::printf("%s\n", line.c_str());
    std::printf("colmap: verification %.1f s, mapping %.1f s, refinement %.1f s\n", r.timings.verification,
                r.timings.mapping, r.timings.refinement);
    if (!r.picture.empty()) std::printf("picture %s\n", r.picture.c_str());
    std::fflush(stdout);
    Check(r.ok(), args->images + ": no model (" + r.failure + "); the summary above says what is known");
  });
}

}  // namespace geodesc::cli
