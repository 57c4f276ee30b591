// The features of one image: keypoints plus one descriptor per keypoint, in
// float32 or in uint8 (quantised), tagged with what produced them so that a
// feature file made by one model is never matched against another's.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "features/keypoint.h"
#include "frames/frame_method.h"

namespace geodesc {

enum class DescriptorKind : uint32_t { kGeoDesc = 0, kSift = 1, kRootSift = 2, kTfeat = 3, kDspSift = 4 };
// Learned descriptors have signed components (GeoDesc, TFeat); SIFT's are >= 0.
inline bool IsLearned(DescriptorKind kind) { return kind == DescriptorKind::kGeoDesc || kind == DescriptorKind::kTfeat; }

const char* DescriptorKindName(DescriptorKind kind);
DescriptorKind ParseDescriptorKind(const std::string& name);  // throws Error

// How a learned descriptor's patches were cut and pooled, beyond the model
// itself: two feature sets of one model are comparable only if these agree
// (stored in .gdf files; pair_matcher.h's CheckComparable refuses the rest).
struct DescriptionSettings {
  int pooling_windows = 1;    // domain-size pooling (describe/domain_pooling.h); 1: one window
  float pooling_step = 0;     // the windows' log2 spacing; 0 with one window
  FrameMethod frames = FrameMethod::kSift;  // how the patches' frames were chosen (frames/frame_method.h)
  bool operator==(const DescriptionSettings& o) const {
    return pooling_windows == o.pooling_windows && pooling_step == o.pooling_step && frames == o.frames;
  }
  bool operator!=(const DescriptionSettings& o) const { return !(*this == o); }
  // "one window", "5 windows 2^0.25 apart", with ", orinet frames" etc. where not SIFT's.
  std::string Name() const;
};

// Records `d` in a result JSON as every command does: domain_pooling (windows),
// pooling_step (only when pooled), frames (the method's name) and affine_shape
// (true for the affine frame methods).
void AddDescriptionTo(const DescriptionSettings& d, nlohmann::json* j);

struct FeatureSet {
  int image_width = 0;
  int image_height = 0;
  Keypoints keypoints;
  // N x D, CV_32F (unit-norm rows) or CV_8U (quantised, see describe/quantize.h).
  cv::Mat descriptors;
  DescriptorKind kind = DescriptorKind::kGeoDesc;
  // Identifies the model (its checksum) for GeoDesc; empty for SIFT/RootSIFT.
  std::string model_id;
  // The ratio the model that made them was calibrated for (its card's
  // matching_ratio, see network/model_file.h), also stored in .gdf files; 0
  // where none is known (SIFT, older models, files written before it was stored).
  float model_ratio = 0;
  DescriptionSettings description;

  size_t size() const { return keypoints.size(); }
  bool quantized() const { return descriptors.type() == CV_8U; }
};

// Float descriptors with unit-norm rows, whatever the stored type (uint8 is
// de-quantised: (q + 0.5 - 128) / 128, then renormalised).
cv::Mat FloatDescriptors(const FeatureSet& features);
cv::Mat FloatDescriptors(const cv::Mat& descriptors);  // CV_32F (returned as is) or CV_8U rows

// Throws Error "<name>: descriptor R holds a non-finite value (NaN or
// infinity)" for the first such row: one NaN row is every other row's nearest
// neighbour at distance 0 (a NaN distance compares false), which silently
// wipes out matching. uint8 descriptors are always finite.
void CheckFiniteDescriptors(const cv::Mat& descriptors, const std::string& name);

}  // namespace geodesc
