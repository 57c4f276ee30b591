#include <iomanip>
#include <iostream>

#include "commands.h"
#include "extraction_flags.h"
#include "features/feature_file.h"
#include "matching/pair_matcher.h"
#include "pipeline/feature_directory.h"
#include "pipeline/pair_matching.h"
#include "reconstruction_flags.h"
#include "util/error.h"
#include "util/process_threads.h"
#include "util/progress.h"

namespace geodesc::cli {

void RegisterMatchPairs(CLI::App& app) {
  struct Args {
    std::string features, pairs = "exhaustive", out, shard;
    RatioFlags ratio;
    int min_matches = 15, threads = 0;
    PairVerificationFlags pair_verification;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "match-pairs", "Match a list of image pairs from a directory of .gdf files into one .gdmatches file "
                     "(one shard of them with --shard; merged by colmap-merge)");
  cmd->add_option("--features", args->features, "directory of .gdf feature files (geodesc extract --out)")
      ->required();
  cmd->add_option("--pairs", args->pairs,
                  "exhaustive | sequential:N (each image with the next N) | auto (exhaustive up to 40 images, else "
                  "sequential:12) | FILE of 'name1 name2' lines")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "the .gdmatches file to write")->required();
  cmd->add_option("--shard", args->shard, "K/N: only the pairs p with p % N == K of the list (0 <= K < N)");
  args->ratio.Add(cmd, "ratio test threshold (default: the descriptor's own, as colmap-export)");
  cmd->add_option("--min-matches", args->min_matches, "drop pairs with fewer matches")->capture_default_str();
  cmd->add_option("--threads", args->threads, "CPU threads of this process (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  args->pair_verification.Add(cmd);
  cmd->callback([args] {
    LimitProcessThreads(args->threads);
    PairMatchingOptions options;
    options.features_dir = args->features;
    options.pairs = args->pairs;
    options.min_matches = args->min_matches;
    if (!args->shard.empty()) options.shard = ParseShard(args->shard);
    // The default ratio is the descriptor's, read off the first feature file.
    const FeatureSet first =
        ReadFeatureFile(FeatureFilePath(args->features, FeatureDirectoryImages(args->features).front()));
    options.matching.ratio = args->ratio.Resolve(DefaultRatio(first));
    options.verification = args->pair_verification.ToOptions();
    ProgressBar bar("match " + options.shard.ToString());
    options.progress = bar.callback();
    PairMatchingResult r = MatchPairsToFile(options, args->out);
    bar.Finish();
    std::cout << std::fixed << std::setprecision(1);  // seconds
    std::cout << "matched " << r.pairs_assigned << " pairs of " << r.images << " images (shard "
              << options.shard.ToString() << "): " << r.pairs_written << " with >= " << options.min_matches
              << " matches, " << r.matches << " matches in " << args->out << " (" << r.seconds << " s)"
              << std::endl;
  });
}

}  // namespace geodesc::cli
