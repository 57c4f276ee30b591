// The ETH local-feature SfM benchmark (paper §4.3): features of an image
// folder -> matching -> COLMAP database -> `colmap matches_importer` ->
// `colmap mapper`, then the statistics of the largest model and, where
// ground-truth cameras exist, the camera accuracy after similarity alignment.
// The baseline is COLMAP's own pipeline (feature_extractor +
// exhaustive_matcher + mapper) on the same images.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "colmap/model_statistics.h"
#include "colmap/reconstruct.h"
#include "evaluation/camera_accuracy.h"
#include "evaluation/ground_truth_cameras.h"
#include "pipeline/colmap_export.h"

namespace geodesc {

struct SfmBenchmarkOptions {
  ColmapExportOptions export_options;  // ours: extraction + matching (ratio 0: none, the paper's setting)
  bool colmap_sift = false;            // run COLMAP's own SIFT pipeline instead of ours
  int colmap_max_features = 8192;      // its --SiftExtraction.max_num_features (same budget as ours)
  colmap::ColmapOptionList colmap_extraction;  // more SiftExtraction.* options for COLMAP's own extractor
  // Verification and mapper options, and the refinement: the same for both
  // paths, so that a row changes one thing for ours and COLMAP's alike.
  colmap::ReconstructionOptions reconstruction;
  // COLMAP's verification (RANSAC) and mapper are not deterministic: > 1
  // repeats them this many times from the same features (sparse/,
  // sparse-run2/, ...; COLMAP's path repeats its matching too) and reports each run.
  int mapping_runs = 1;
  std::map<std::string, GroundTruthCamera> ground_truth;  // empty: no camera accuracy
  ProgressCallback stage_progress;     // (stage done, stages)
};

// One verification + mapping of the features.
struct SfmMappingRun {
  std::string model_dir;
  colmap::ModelStatistics statistics;
  bool has_accuracy = false;
  CameraAccuracy accuracy;
  double seconds = 0;  // (COLMAP's matching +) verification + mapping (+ refinement)
};

struct SfmBenchmarkResult {
  std::string method;  // "geodesc", "sift", "rootsift", "colmap-sift"
  size_t images = 0;
  // From the database after verification, for both paths: keypoints, raw
  // matches and their pairs, matches that COLMAP's verification kept.
  size_t keypoints = 0, matched_pairs = 0, matches = 0, verified_matches = 0;
  std::string model_id, model_name;  // the GeoDesc model used; empty for SIFT and COLMAP's SIFT
  std::string model_dir;
  colmap::ModelStatistics statistics;
  bool has_accuracy = false;
  CameraAccuracy accuracy;
  double features_seconds = 0, matching_seconds = 0, verification_seconds = 0, mapping_seconds = 0,
         refinement_seconds = 0;
  std::vector<SfmMappingRun> runs;  // every mapping, the first being the one above
  nlohmann::json ToJson() const;
};

// Works in `work_dir` (created; must not hold an earlier run's database):
// database.db, sparse/N (and sparse/refined), logs/ and sparse/logs/. Throws Error if mapping reconstructs nothing.
SfmBenchmarkResult RunSfmBenchmark(const std::string& image_dir, const std::string& work_dir,
                                   const SfmBenchmarkOptions& options);

// Registered poses of a model, keyed by image name.
std::map<std::string, CameraPose> PosesOf(const colmap::SparseModel& model);
std::map<std::string, CameraPose> PosesOf(const std::map<std::string, GroundTruthCamera>& cameras);

}  // namespace geodesc
