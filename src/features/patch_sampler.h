// The similarity-transform crop of the GeoDesc paper, Eq. (1): for a keypoint
// (x, y, sigma, theta) the 32x32 output grid (u, v) in [-1, 15/16]^2 maps to
//   image point = (x, y) + (k sigma / 2) * R(theta) * (u, v),
// so the patch covers a k*sigma square centred on the keypoint (the keypoint is
// at output pixel (16, 16)) and rotated by its orientation. A keypoint with an
// affine shape S (features/affine_shape.h) replaces R(theta) by its
// KeypointFrame, S R(phi): the square becomes a parallelogram on its ellipse.
// Samples are taken
// bilinearly, border replicated, from the scale-space level whose blur is
// nearest to level_blur * sigma (1 by default; the reference's half_sigma is
// 0.5, which gives sharper patches).
#pragma once

#include <cstdint>
#include <vector>

#include "features/keypoint.h"
#include "image/scale_space.h"

namespace geodesc {

// The two window sizes in use: the paper's text (12 sigma) and the released
// reference model's (the SIFT descriptor support, 2 * 3 * sqrt(2) * 5/2 sigma).
constexpr double kPaperWindowK = 12.0;
constexpr double kReferenceWindowK = 21.213203435596427;  // 15 * sqrt(2)

struct PatchSamplerOptions {
  int patch_size = 32;
  double window_k = kPaperWindowK;
  // The blur of the level sampled, in units of the keypoint sigma. With k = 21.2
  // and 32 pixels, 1 is a blur of 1.5 patch pixels.
  double level_blur = 1.0;
  // Standardise each patch as it is cropped (one pass over the output, which
  // for 10k patches is 40 MB and far outside the cache).
  bool standardize = false;
  // AVX-512 gathers for patches inside their level (16 samples at a time),
  // where the CPU has AVX-512F (util/cpu_features.h); false, or a CPU without
  // it: the scalar loop (the reference in tests and benchmarks).
  bool simd = true;
  void Check() const;
};

// The 2x2 matrix [[a, b], [c, d]] from patch directions (u, v) to image
// directions. R(orientation) for a keypoint without affine shape; else S R(phi),
// with phi chosen so that the patch's u axis still points along the keypoint's
// orientation in the image (S^-1 (cos, sin) has angle phi).
struct PatchFrame {
  float a = 1, b = 0, c = 0, d = 1;
};
PatchFrame KeypointFrame(const Keypoint& kp);

// The keypoint's full frame in image pixels, kp.scale * KeypointFrame(kp) (what
// feature files, COLMAP databases and prepared scenes store).
PatchFrame ScaledKeypointFrame(const Keypoint& kp);

// The inverse: sets kp's scale, orientation and shape so that
// kp.scale * KeypointFrame(kp) is `frame` (any 2x2 of positive determinant:
// scale sqrt(det), shape the symmetric factor of its polar decomposition,
// orientation the angle of its first column). Position and response are kept.
// Throws Error for a determinant <= 0 or a non-finite entry.
void SetKeypointFrame(const PatchFrame& frame, Keypoint* kp);

// Crops one patch (raw values 0..255, or standardised; row-major patch_size^2 floats) per
// keypoint into `out`, which must hold keypoints.size() * patch_size^2 floats.
// Threads over keypoints; no per-patch allocation.
void SamplePatches(const ScaleSpace& scale_space, const Keypoints& keypoints,
                   const PatchSamplerOptions& options, float* out);

// The sampler of the wide crops that keypoint-frame training reads (crops.bin):
// `size` pixels over `span` x the patch's window, in the patch's frame, at a
// blur of 0.75 crop pixels, as the frame stage samples its networks' input
// (FrameNetworkSampler), not at the patch's level_blur: a frame network trained
// on crops as soft as the descriptor's patches would see sharper input at run time.
PatchSamplerOptions WideCropSampler(const PatchSamplerOptions& patch, int size, double span);

// The scale-space blur a patch of this keypoint scale is sampled from.
inline double SampledBlur(double scale, const PatchSamplerOptions& options) { return scale * options.level_blur; }

// The largest and smallest keypoint scales, to size the scale space (0 for none).
double MaxScale(const Keypoints& keypoints);
double MinScale(const Keypoints& keypoints);

// One patch of `area` floats, in place.
void StandardizePatch(float* patch, size_t area);

// In-place per-patch standardisation: (p - mean) / (std + 1e-8), population std.
void StandardizePatches(float* patches, size_t count, int patch_size);

// Rounds raw patches to uint8 (for the training data files).
std::vector<uint8_t> PatchesToU8(const float* patches, size_t count, int patch_size);

}  // namespace geodesc
