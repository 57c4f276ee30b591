#include "matching/geometric_verification.h"

#include <opencv2/calib3d.hpp>

#include "util/error.h"

namespace geodesc {

GeometryModel ParseGeometryModel(const std::string& name) {
  if (name == "fundamental") return GeometryModel::kFundamental;
  if (name == "homography") return GeometryModel::kHomography;
  throw Error("unknown geometry '" + name + "' (expected fundamental or homography)");
}

RansacMethod ParseRansacMethod(const std::string& name) {
  if (name == "ransac") return RansacMethod::kRansac;
  if (name == "usac") return RansacMethod::kUsacAccurate;
  if (name == "magsac") return RansacMethod::kMagsac;
  throw Error("unknown estimator '" + name + "' (expected ransac, usac or magsac)");
}

void VerificationOptions::Check() const {
  geodesc::Check(threshold_px > 0, "RANSAC threshold must be positive");
  geodesc::Check(confidence > 0 && confidence < 1, "RANSAC confidence must be in (0, 1)");
  geodesc::Check(max_iterations > 0, "RANSAC iterations must be positive");
}

VerificationResult VerifyMatches(const Keypoints& a, const Keypoints& b,
                                 const std::vector<Match>& matches, const VerificationOptions& options) {
  options.Check();
  VerificationResult result;
  result.inlier.assign(matches.size(), false);
  const size_t min_matches = options.model == GeometryModel::kFundamental ? 8 : 4;
  if (matches.size() < min_matches) return result;
  std::vector<cv::Point2f> pa, pb;
  pa.reserve(matches.size());
  pb.reserve(matches.size());
  for (const Match& m : matches) {
    pa.emplace_back(a[m.a].x, a[m.a].y);
    pb.emplace_back(b[m.b].x, b[m.b].y);
  }
  cv::Mat mask;
  // OpenCV's method constants are of different unnamed enums: pick them as ints.
  const bool fundamental = options.model == GeometryModel::kFundamental;
  int method = fundamental ? static_cast<int>(cv::FM_RANSAC) : static_cast<int>(cv::RANSAC);
  if (options.method == RansacMethod::kUsacAccurate) method = cv::USAC_ACCURATE;
  if (options.method == RansacMethod::kMagsac) method = cv::USAC_MAGSAC;
  if (fundamental) {
    result.model = cv::findFundamentalMat(pa, pb, method, options.threshold_px, options.confidence,
                                          options.max_iterations, mask);
  } else {
    result.model = cv::findHomography(pa, pb, method, options.threshold_px, mask, options.max_iterations,
                                      options.confidence);
  }
  if (result.model.empty() || mask.empty()) return result;
  if (result.model.rows > 3) result.model = result.model.rowRange(0, 3).clone();  // F may return 9x3
  for (size_t i = 0; i < matches.size(); ++i) {
    result.inlier[i] = mask.at<uint8_t>(static_cast<int>(i)) != 0;
    result.num_inliers += result.inlier[i];
  }
  return result;
}

}  // namespace geodesc
