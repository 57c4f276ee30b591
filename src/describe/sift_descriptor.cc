#include "describe/sift_descriptor.h"

#include <opencv2/features2d.hpp>

#include "features/sift_detector.h"
#include "util/error.h"

namespace geodesc {

cv::Mat ComputeSiftDescriptors(const cv::Mat& gray, const Keypoints& keypoints, bool root) {
  cv::Mat out(static_cast<int>(keypoints.size()), 128, CV_32F);
  if (keypoints.empty()) return out;
  std::vector<cv::KeyPoint> cv_kps;
  cv_kps.reserve(keypoints.size());
  for (const Keypoint& kp : keypoints) cv_kps.push_back(ToCvKeyPoint(kp));
  const size_t n = cv_kps.size();
  // cv::SIFT::compute keeps the order but may drop keypoints; tag each with its
  // index (class_id) to put descriptors back in place.
  for (size_t i = 0; i < n; ++i) cv_kps[i].class_id = static_cast<int>(i);
  cv::Mat desc;
  cv::SIFT::create()->compute(gray, cv_kps, desc);
  out.setTo(0);
  for (int r = 0; r < desc.rows; ++r) {
    int i = cv_kps[static_cast<size_t>(r)].class_id;
    NormalizeSiftRow(desc.row(r), root, out.row(i));
  }
  return out;
}

void NormalizeSiftRow(const cv::Mat& raw, bool root, cv::Mat dst) {
  if (root) {
    double l1 = cv::norm(raw, cv::NORM_L1);
    if (l1 > 0) cv::sqrt(raw / l1, dst);
  } else {
    double l2 = cv::norm(raw);
    if (l2 > 0) dst = raw / l2;
  }
  // Renormalise: sqrt of an L1-normalised vector already has unit norm.
  double n2 = cv::norm(dst);
  if (n2 > 0) dst /= n2;
}

}  // namespace geodesc
