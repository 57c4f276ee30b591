// Geometric similarity of patch pairs and image pairs (paper §3.3). Both
// measure how much the viewpoint changes between two observations of a 3D
// point P with normal n seen from camera centres Ci and Cj:
//   S_patch = g(angle Ci P Cj, sigma_1) * g(angle(Ci - P, n) - angle(Cj - P, n), sigma_2)
// with g(a, s) = exp(-a^2 / (2 s^2)); s_1 is the change of viewing direction,
// s_2 the change of incidence on the local surface. S_image is the mean S_patch
// over the points an image pair shares.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace geodesc {

struct SimilarityOptions {
  double sigma_intersection_deg = 15.0;  // sigma_1 (paper: 15 degrees)
  double sigma_incidence_deg = 20.0;     // sigma_2 (paper: 20 degrees)

  // Throws Error unless both sigmas are finite and positive.
  void Check() const;
};

// g(a, s) = exp(-a^2 / (2 s^2)); throws Error unless sigma_deg > 0.
double AngleGaussian(double angle_deg, double sigma_deg);

// The angle between two vectors in degrees, in [0, 180]; atan2-based, so exact
// near 0 and 180. Throws Error if either vector is zero or not finite.
double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

struct PatchSimilarityTerms {
  double intersection_deg = 0;    // angle Ci P Cj
  double incidence_i_deg = 0;     // angle between Ci - P and n
  double incidence_j_deg = 0;     // angle between Cj - P and n
  double s1 = 1, s2 = 1, value = 1;  // value = s1 * s2
};

// Both terms and the angles they come from. `normal` need not be unit length;
// throws Error if a camera centre coincides with P or the normal is zero.
PatchSimilarityTerms PatchSimilarityTermsOf(const Eigen::Vector3d& point,
                                            const Eigen::Vector3d& normal,
                                            const Eigen::Vector3d& centre_i,
                                            const Eigen::Vector3d& centre_j,
                                            const SimilarityOptions& options = {});

// S_patch in [0, 1]; 1 for identical viewpoints.
double PatchSimilarity(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                       const Eigen::Vector3d& centre_i, const Eigen::Vector3d& centre_j,
                       const SimilarityOptions& options = {});

// S_image: the mean of the patch similarities of an image pair's shared
// points; throws Error on an empty list (the similarity of two images that
// share nothing is undefined, not 0 or 1).
double ImageSimilarity(const std::vector<double>& patch_similarities);

}  // namespace geodesc
