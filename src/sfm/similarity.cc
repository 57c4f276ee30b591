#include "sfm/similarity.h"

#include <Eigen/Geometry>  // cross()
#include <cmath>
#include <string>

#include "util/error.h"

namespace geodesc {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

void SimilarityOptions::Check() const {
  geodesc::Check(std::isfinite(sigma_intersection_deg) && sigma_intersection_deg > 0,
                 "similarity: sigma_intersection_deg must be > 0, got " +
                     std::to_string(sigma_intersection_deg));
  geodesc::Check(std::isfinite(sigma_incidence_deg) && sigma_incidence_deg > 0,
                 "similarity: sigma_incidence_deg must be > 0, got " +
                     std::to_string(sigma_incidence_deg));
}

double AngleGaussian(double angle_deg, double sigma_deg) {
  Check(std::isfinite(sigma_deg) && sigma_deg > 0,
        "AngleGaussian: sigma must be > 0, got " + std::to_string(sigma_deg));
  return std::exp(-angle_deg * angle_deg / (2.0 * sigma_deg * sigma_deg));
}

double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  Check(a.allFinite() && b.allFinite(), "AngleBetweenDeg: non-finite vector");
  const double cross = a.cross(b).norm();
  const double dot = a.dot(b);
  Check(cross > 0 || dot != 0, "AngleBetweenDeg: zero-length vector");
  return std::atan2(cross, dot) * 180.0 / kPi;
}

PatchSimilarityTerms PatchSimilarityTermsOf(const Eigen::Vector3d& point,
                                            const Eigen::Vector3d& normal,
                                            const Eigen::Vector3d& centre_i,
                                            const Eigen::Vector3d& centre_j,
                                            const SimilarityOptions& options) {
  options.Check();
  const Eigen::Vector3d ray_i = centre_i - point;
  const Eigen::Vector3d ray_j = centre_j - point;
  Check(ray_i.squaredNorm() > 0 && ray_j.squaredNorm() > 0,
        "PatchSimilarity: a camera centre coincides with the point");
  Check(normal.squaredNorm() > 0 && normal.allFinite(), "PatchSimilarity: zero or non-finite normal");
  PatchSimilarityTerms terms;
  terms.intersection_deg = AngleBetweenDeg(ray_i, ray_j);
  terms.incidence_i_deg = AngleBetweenDeg(ray_i, normal);
  terms.incidence_j_deg = AngleBetweenDeg(ray_j, normal);
  terms.s1 = AngleGaussian(terms.intersection_deg, options.sigma_intersection_deg);
  terms.s2 = AngleGaussian(terms.incidence_i_deg - terms.incidence_j_deg, options.sigma_incidence_deg);
  terms.value = terms.s1 * terms.s2;
  return terms;
}

double PatchSimilarity(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                       const Eigen::Vector3d& centre_i, const Eigen::Vector3d& centre_j,
                       const SimilarityOptions& options) {
  return PatchSimilarityTermsOf(point, normal, centre_i, centre_j, options).value;
}

double ImageSimilarity(const std::vector<double>& patch_similarities) {
  Check(!patch_similarities.empty(), "ImageSimilarity: no shared points");
  double sum = 0;
  for (double s : patch_similarities) sum += s;
  return sum / static_cast<double>(patch_similarities.size());
}

}  // namespace geodesc
