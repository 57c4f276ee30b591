// Flags shared by every subcommand that extracts features.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "describe/feature_extractor.h"
#include "describe/view_synthesis_options.h"
#include "image/image_io.h"
#include "matching/matcher.h"
#include "matching/pair_matcher.h"

namespace geodesc::cli {

// --model's help, the same wherever a descriptor is chosen.
inline constexpr const char* kModelHelp =
    "GeoDesc model file (.gdm; default: the shipped model), or with --descriptor tfeat its weights "
    "(default: GEODESC_TFEAT_WEIGHTS, else ../shared/models/tfeat-liberty.params)";

struct ExtractionFlags {
  std::string descriptor = "geodesc";
  std::string model;
  int max_keypoints = 8192;
  std::string keep_by = "scale";  // the budget's selection: scale | response
  double contrast_threshold = SiftDetectorOptions{}.contrast_threshold;
  std::string frames = "default";  // frames/frame_method.h; a command may set its own default first
  CLI::Option* frames_given = nullptr;  // --frames, to tell a given value from the default
  bool upright = false;         // --upright: --frames upright
  bool affine_shape = false;    // --affine-shape: --frames baumberg
  int domain_pooling = 1;  // windows a descriptor is pooled over (1: off)
  double pooling_step = DomainPoolingOptions{}.step_log2;
  double tile_detection_mp = SiftDetectorOptions{}.tile_above_megapixels;
  bool quantize = false;
  int batch_size = 512;
  int threads = 0;  // CPU threads of one process (0: all cores)
  std::string device = "auto";
  std::string precision;  // empty: NetworkOptions' default
  int dims = 0;           // > 0: PCA-compacted GeoDesc descriptors
  std::string pca;        // the PCA file (empty: the model's side file)
  int64_t max_image_pixels = kDefaultMaxImagePixels;  // refused before decoding above this

  bool view_synthesis = false;  // extract, colmap-export: add the synthetic views' features
  ViewSynthesisOptions views;

  void Add(CLI::App* cmd, bool with_quantize = true);
  // --view-synthesis and --vs-keypoints for the commands that write one feature
  // set per image (match has its own, matching the views pair by pair).
  void AddViewSynthesis(CLI::App* cmd);
  ExtractionOptions ToOptions() const;
  // The matcher's neighbour search on --device (empty: the CPU search).
  NeighbourSearch MatchingSearch() const;
};

// --ratio (and --no-ratio), read by RatioTestOptions' one rule
// (matching/pair_matcher.h): no flag, the command's default; --no-ratio, no
// ratio test; a threshold in (0, 1); anything else a one-line error.
struct RatioFlags {
  float threshold = 0;
  bool off = false;
  CLI::Option* given = nullptr;
  // `help`: --ratio's help, saying what no flag means on this command.
  void Add(CLI::App* cmd, const std::string& help, bool with_off = true);
  RatioTestOptions ToOptions() const;
  // MatchOptions::ratio, `own` where no flag was given; throws Error for a bad --ratio.
  float Resolve(float own) const { return ToOptions().Resolve(own); }
};

// Features of `path`: read if it is a .gdf feature file, else extracted from
// the image with `extractor` (created on first use from `flags`). Flags that
// shape the descriptors (--dims) must agree with a feature file's.
FeatureSet LoadOrExtract(const std::string& path, const ExtractionFlags& flags,
                         std::unique_ptr<FeatureExtractor>* extractor);

}  // namespace geodesc::cli
