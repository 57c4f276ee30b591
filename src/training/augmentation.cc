#include "training/augmentation.h"

#include <algorithm>
#include <cmath>

#include "features/patch_sampler.h"

namespace geodesc {

int RandomPairTransform(const AugmentationOptions& options, std::mt19937_64& rng) {
  int t = 0;
  if (options.flip && (rng() & 1)) t |= 1;
  if (options.rotate90) t |= static_cast<int>((rng() >> 1) & 3) << 1;
  return t;
}

void AugmentPatch(const uint8_t* src, int transform, const AugmentationOptions& options, bool photometric,
                  std::mt19937_64& rng, float* dst) {
  constexpr int n = 32;
  const bool flip = transform & 1;
  const int turns = (transform >> 1) & 3;
  float gain = 1, bias = 0, gamma = 1;
  if (photometric && options.photometric) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    bias = u(rng) * options.brightness;
    gain = 1.0f + u(rng) * options.contrast;
    gamma = 1.0f + u(rng) * options.gamma;
  }
  float lut[256];  // the photometric change as a table of the 256 grey levels
  for (int v = 0; v < 256; ++v) {
    float x = static_cast<float>(v);
    if (gamma != 1.0f) x = 255.0f * std::pow(x / 255.0f, gamma);
    lut[v] = std::min(255.0f, std::max(0.0f, gain * x + bias));
  }
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      // Output (r, c) reads the source pixel that the transform moves there.
      int sr = r, sc = c;
      for (int k = 0; k < turns; ++k) { int t = sr; sr = n - 1 - sc; sc = t; }
      if (flip) sc = n - 1 - sc;
      dst[r * n + c] = lut[src[sr * n + sc]];
    }
  }
  StandardizePatch(dst, static_cast<size_t>(n) * n);
}

}  // namespace geodesc
