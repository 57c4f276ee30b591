// Data augmentation (paper §3.6): random flips and 90-degree rotations applied
// identically to both patches of a pair (so they still match), and brightness,
// contrast and gamma changes applied to each patch independently, with
// saturation at [0, 255] (a purely affine change would be undone by the
// standardisation, so gamma and clipping are what make it bite).
//
// Beyond the paper (off by default): Gaussian noise, and a small random
// similarity-plus-anisotropy warp of each patch on its own (as the authors'
// later TFMatch code does), so that the network does not learn to tell
// apart patches shifted by a pixel. The warp resamples the stored 32x32
// patch with borders replicated; at these sizes it touches a 2-3 pixel rim.
#pragma once

#include <cstdint>
#include <random>

namespace geodesc {

struct AugmentationOptions {
  bool flip = true;
  bool rotate90 = true;
  bool photometric = true;
  float brightness = 20.0f;  // +- grey levels
  float contrast = 0.25f;    // gain in [1 - c, 1 + c]
  float gamma = 0.25f;       // exponent in [1 - g, 1 + g]
  float noise = 0.0f;        // std of additive Gaussian noise, grey levels (0: none, as the paper)
  float jitter_shift = 0.0f;        // +- pixels, each axis
  float jitter_scale = 0.0f;        // scale 2^[-s, s]
  float jitter_rotation = 0.0f;     // +- degrees
  float jitter_anisotropy = 0.0f;   // axis ratio 2^[-a, a]
  bool jitter() const { return jitter_shift > 0 || jitter_scale > 0 || jitter_rotation > 0 || jitter_anisotropy > 0; }
  void Check() const;
};

// Geometric transform of a pair: bit 0 = horizontal flip, bits 1-2 = number
// of quarter turns.
int RandomPairTransform(const AugmentationOptions& options, std::mt19937_64& rng);

// Writes the transformed, photometrically changed, standardised 32x32 patch.
void AugmentPatch(const uint8_t* src, int transform, const AugmentationOptions& options, bool photometric,
                  std::mt19937_64& rng, float* dst);

}  // namespace geodesc
