// Match sets (paper §3.4): for every image pair, the ground-truth patch
// correspondences given by the 3D points both images observe, each with its
// patch similarity, plus the pair's image similarity. Pairs that are too
// similar (S_image > 0.85 in the paper) teach the descriptor little and are
// flagged so that batch construction can skip them.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "sfm/scene_geometry.h"
#include "sfm/similarity.h"

namespace geodesc {

struct MatchSetOptions {
  SimilarityOptions similarity;
  // Pairs with S_image above this are flagged too_similar (paper: 0.85).
  double max_image_similarity = 0.85;
  // Pairs sharing fewer kept points are left out.
  int min_matches = 1;

  // Throws Error on a value outside its range.
  void Check() const;
};

struct PatchCorrespondence {
  int point = -1;    // index into SceneGeometry::points
  int track_i = -1;  // index into points[point].track of the observation in image_i
  int track_j = -1;  // ... and in image_j
  int keypoint_i = -1;  // track[track_i].keypoint, copied for convenience
  int keypoint_j = -1;
  double s_patch = 0;
};

struct ImagePairMatchSet {
  int image_i = -1;  // image_i < image_j
  int image_j = -1;
  std::vector<PatchCorrespondence> matches;  // ordered by point index
  double image_similarity = 0;               // mean s_patch
  bool too_similar = false;                  // image_similarity > max_image_similarity
};

struct MatchSetStats {
  size_t points_used = 0;            // kept, with a normal and >= 2 images
  size_t points_discarded = 0;       // not kept by the mask
  size_t points_without_normal = 0;  // kept but normal zero / non-finite
  // Observations left out because their point is seen twice in the same image
  // (which of the two is the true match is unknown) or sits on the camera centre.
  size_t observations_ambiguous = 0;
  size_t pairs = 0;
  size_t pairs_too_similar = 0;
  size_t correspondences = 0;
};

struct MatchSets {
  std::vector<ImagePairMatchSet> pairs;  // ordered by (image_i, image_j)
  MatchSetStats stats;
};

// `keep` is the visibility mask (empty = all points) and `normals` one normal
// per point (Zero() where unknown, e.g. NormalResult::normals).
MatchSets BuildMatchSets(const SceneGeometry& scene, const std::vector<bool>& keep,
                         const std::vector<Eigen::Vector3d>& normals,
                         const MatchSetOptions& options = {});

}  // namespace geodesc
