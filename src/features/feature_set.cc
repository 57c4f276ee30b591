#include "features/feature_set.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "util/error.h"

namespace geodesc {

const char* DescriptorKindName(DescriptorKind kind) {
  switch (kind) {
    case DescriptorKind::kGeoDesc: return "geodesc";
    case DescriptorKind::kSift: return "sift";
    case DescriptorKind::kRootSift: return "rootsift";
    case DescriptorKind::kTfeat: return "tfeat";
    case DescriptorKind::kDspSift: return "dspsift";
  }
  return "unknown";
}

std::string DescriptionSettings::Name() const {
  std::string name = "one window";
  if (pooling_windows > 1) {
    char step[32];
    std::snprintf(step, sizeof(step), "%g", pooling_step);
    name = std::to_string(pooling_windows) + " windows 2^" + step + " apart";
  }
  return frames == FrameMethod::kSift ? name : name + ", " + FrameMethodName(frames) + " frames";
}

void AddDescriptionTo(const DescriptionSettings& d, nlohmann::json* j) {
  (*j)["domain_pooling"] = d.pooling_windows;
  if (d.pooling_windows > 1) (*j)["pooling_step"] = d.pooling_step;
  (*j)["frames"] = FrameMethodName(d.frames);
  (*j)["affine_shape"] = IsAffine(d.frames);
}

DescriptorKind ParseDescriptorKind(const std::string& name) {
  if (name == "geodesc") return DescriptorKind::kGeoDesc;
  if (name == "sift") return DescriptorKind::kSift;
  if (name == "rootsift") return DescriptorKind::kRootSift;
  if (name == "tfeat") return DescriptorKind::kTfeat;
  if (name == "dspsift") return DescriptorKind::kDspSift;
  throw Error("unknown descriptor '" + name + "' (expected geodesc, sift, rootsift, dspsift or tfeat)");
}

void CheckFiniteDescriptors(const cv::Mat& descriptors, const std::string& name) {
  if (descriptors.empty() || (descriptors.depth() != CV_32F && descriptors.depth() != CV_64F)) return;
  cv::Point at;
  if (cv::checkRange(descriptors, true, &at)) return;
  throw Error(name + ": descriptor " + std::to_string(at.y) + " holds a non-finite value (NaN or infinity)");
}

cv::Mat FloatDescriptors(const FeatureSet& features) { return FloatDescriptors(features.descriptors); }

cv::Mat FloatDescriptors(const cv::Mat& descriptors) {
  cv::Mat out;
  if (descriptors.empty()) return cv::Mat(0, 128, CV_32F);
  if (descriptors.type() == CV_32F) return descriptors;
  Check(descriptors.type() == CV_8U, "descriptors must be CV_32F or CV_8U");
  // q = floor(128 f + 128): the bin centre is (q + 0.5 - 128) / 128.
  descriptors.convertTo(out, CV_32F, 1.0 / 128.0, (0.5 - 128.0) / 128.0);
  for (int i = 0; i < out.rows; ++i) {
    cv::Mat row = out.row(i);
    double n = cv::norm(row);
    if (n > 0) row /= n;
  }
  return out;
}

}  // namespace geodesc
