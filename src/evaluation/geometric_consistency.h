// How well a reconstruction's matches and tracks agree with the true cameras
// (beyond the paper). The mapper's reprojection error cannot show a wrong
// observation that bundle adjustment has absorbed; the distance to the true
// epipolar lines can. Used to find out why one descriptor's cameras are less
// accurate than another's on the same keypoints (docs/results/reconstruction).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "colmap/database.h"
#include "colmap/sparse_model.h"
#include "evaluation/ground_truth_cameras.h"

namespace geodesc {

struct GeometricConsistencyOptions {
  // Distances (pixels, symmetric epipolar) whose exceedance is counted.
  std::vector<double> thresholds_px = {1, 2, 4};
  void Check() const;
};

// A distribution of symmetric epipolar distances under the true cameras.
struct EpipolarErrors {
  size_t count = 0;
  double median_px = 0, mean_px = 0, p90_px = 0;
  std::vector<double> thresholds_px;
  std::vector<double> fraction_above;  // one per threshold
  nlohmann::json ToJson() const;
};

EpipolarErrors SummariseEpipolarErrors(const std::vector<double>& distances_px,
                                       const std::vector<double>& thresholds_px);

struct TrackConsistency {
  size_t points = 0;           // 3D points with at least two observations in the ground truth
  EpipolarErrors observation_pairs;  // every pair of observations of a point
  // Per threshold: the share of points with some pair of observations farther
  // apart than it (a track that holds a wrong observation).
  std::vector<double> points_above;
  nlohmann::json ToJson() const;
};

// The inlier matches of every verified pair in a COLMAP database whose two
// images have ground truth. Throws Error if the database's cameras are not the
// ground truth's size (the images were scaled) or no pair has ground truth.
EpipolarErrors VerifiedMatchConsistency(const colmap::Database& database,
                                        const std::map<std::string, GroundTruthCamera>& ground_truth,
                                        const GeometricConsistencyOptions& options);

// The tracks of a sparse model, against the ground truth of its images.
TrackConsistency ModelTrackConsistency(const colmap::SparseModel& model,
                                       const std::map<std::string, GroundTruthCamera>& ground_truth,
                                       const GeometricConsistencyOptions& options);

}  // namespace geodesc
