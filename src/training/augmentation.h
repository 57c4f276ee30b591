// Data augmentation (paper §3.6): random flips and 90-degree rotations applied
// identically to both patches of a pair (so they still match), and brightness,
// contrast and gamma changes applied to each patch independently, with
// saturation at [0, 255] (a purely affine change would be undone by the
// standardisation, so gamma and clipping are what make it bite).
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
};

// Geometric transform of a pair: bit 0 = horizontal flip, bits 1-2 = number
// of quarter turns.
int RandomPairTransform(const AugmentationOptions& options, std::mt19937_64& rng);

// Writes the transformed, photometrically changed, standardised 32x32 patch.
void AugmentPatch(const uint8_t* src, int transform, const AugmentationOptions& options, bool photometric,
                  std::mt19937_64& rng, float* dst);

}  // namespace geodesc
