// The frame stage of extraction (detect -> frame -> patch -> describe): how
// each keypoint's local frame, the square or parallelogram its patch is cut
// on, is chosen. Every method keeps the detector's keypoints (position and
// scale), so that the methods are compared on the same points.
//   sift           the detector's orientation on a circle (the paper's frame);
//   upright        orientation 0 on a circle;
//   baumberg       Baumberg's affine shape iteration (features/affine_shape.h);
//   orinet         OriNet's orientation on a circle (frames/frame_estimator.h);
//   affnet         AffNet's affine shape, the detector's orientation;
//   affnet+orinet  AffNet's shape, then OriNet's orientation in it, as their
//                  authors apply them.
#pragma once

#include <cstdint>
#include <string>

namespace geodesc {

// Stored in feature files (features/feature_file.h): values never change.
enum class FrameMethod : uint32_t {
  kSift = 0,
  kUpright = 1,
  kBaumberg = 2,
  kOriNet = 3,
  kAffNet = 4,
  kAffNetOriNet = 5,
};

const char* FrameMethodName(FrameMethod method);
// Throws Error listing the methods.
FrameMethod ParseFrameMethod(const std::string& name);
// "sift, upright, baumberg, orinet, affnet or affnet+orinet".
std::string FrameMethodNames();
bool IsValidFrameMethod(uint32_t value);

inline bool UsesAffNet(FrameMethod m) { return m == FrameMethod::kAffNet || m == FrameMethod::kAffNetOriNet; }
inline bool UsesOriNet(FrameMethod m) { return m == FrameMethod::kOriNet || m == FrameMethod::kAffNetOriNet; }
// Frames other than a circle (the patch is cut on an ellipse).
inline bool IsAffine(FrameMethod m) { return m == FrameMethod::kBaumberg || UsesAffNet(m); }

}  // namespace geodesc
