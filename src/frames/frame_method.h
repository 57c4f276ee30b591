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
//   ours-orinet, ours-affnet, ours
//                  the same three with the project's own networks, trained
//                  from SfM geometry (`geodesc train-frames`; models/frames/):
//                  orientation alone, shape alone, shape then orientation.
//   default        the extraction's default for its descriptor, chosen on the
//                  validation scenes' real pairs (describe/feature_extractor.h's
//                  DefaultFrameMethod); resolved before any frame is set.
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
  kOursOriNet = 6,
  kOursAffNet = 7,
  kOurs = 8,
  kDefault = 255,  // never stored: resolved to one of the above first
};

const char* FrameMethodName(FrameMethod method);
// Throws Error listing the methods.
FrameMethod ParseFrameMethod(const std::string& name);
// "sift, upright, baumberg, orinet, affnet, affnet+orinet, ours-orinet, ours-affnet or ours".
std::string FrameMethodNames();
bool IsValidFrameMethod(uint32_t value);

// A shape network (AffNet's architecture) / an orientation network (OriNet's).
inline bool UsesAffNet(FrameMethod m) {
  return m == FrameMethod::kAffNet || m == FrameMethod::kAffNetOriNet || m == FrameMethod::kOursAffNet ||
         m == FrameMethod::kOurs;
}
inline bool UsesOriNet(FrameMethod m) {
  return m == FrameMethod::kOriNet || m == FrameMethod::kAffNetOriNet || m == FrameMethod::kOursOriNet ||
         m == FrameMethod::kOurs;
}
// The project's own weights (models/frames/) rather than the published ones.
inline bool UsesOwnFrameWeights(FrameMethod m) {
  return m == FrameMethod::kOursOriNet || m == FrameMethod::kOursAffNet || m == FrameMethod::kOurs;
}
// Frames other than a circle (the patch is cut on an ellipse).
inline bool IsAffine(FrameMethod m) { return m == FrameMethod::kBaumberg || UsesAffNet(m); }

}  // namespace geodesc
