#include "training/augmentation.h"

#include <algorithm>
#include <cmath>

#include "features/patch_sampler.h"
#include "util/error.h"

namespace geodesc {

void AugmentationOptions::Check() const {
  geodesc::Check(brightness >= 0 && brightness <= 255 && contrast >= 0 && contrast < 1 && gamma >= 0 && gamma < 1 &&
                     noise >= 0 && noise <= 64,
                 "config: augmentation strengths out of range (brightness [0, 255], contrast and gamma [0, 1), "
                 "noise [0, 64])");
  geodesc::Check(jitter_shift >= 0 && jitter_shift <= 8 && jitter_scale >= 0 && jitter_scale <= 1 &&
                     jitter_rotation >= 0 && jitter_rotation <= 180 && jitter_anisotropy >= 0 &&
                     jitter_anisotropy <= 1,
                 "config: jitter out of range (shift [0, 8] px, scale and anisotropy [0, 1] octaves, rotation "
                 "[0, 180] degrees)");
}

int RandomPairTransform(const AugmentationOptions& options, std::mt19937_64& rng) {
  int t = 0;
  if (options.flip && (rng() & 1)) t |= 1;
  if (options.rotate90) t |= static_cast<int>((rng() >> 1) & 3) << 1;
  return t;
}

namespace {

// Resamples the 32x32 patch in place through a random warp about its centre
// (bilinear, borders replicated).
void Jitter(const AugmentationOptions& o, std::mt19937_64& rng, float* patch) {
  constexpr int n = 32;
  constexpr float kCentre = (n - 1) / 2.0f;
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const float scale = std::exp2(u(rng) * o.jitter_scale), aniso = std::exp2(u(rng) * o.jitter_anisotropy);
  const float angle = u(rng) * o.jitter_rotation * static_cast<float>(M_PI / 180.0);
  const float tx = u(rng) * o.jitter_shift, ty = u(rng) * o.jitter_shift;
  // Output pixel p reads source c + R (S (p - c)) + t, S = diag(scale aniso, scale / aniso).
  const float ca = std::cos(angle), sa = std::sin(angle), sx = scale * aniso, sy = scale / aniso;
  float src[n * n];
  std::copy(patch, patch + n * n, src);
  auto at = [&](int r, int c) { return src[std::clamp(r, 0, n - 1) * n + std::clamp(c, 0, n - 1)]; };
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const float u0 = (c - kCentre) * sx, v0 = (r - kCentre) * sy;
      const float x = kCentre + ca * u0 - sa * v0 + tx, y = kCentre + sa * u0 + ca * v0 + ty;
      const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
      const float fx = x - x0, fy = y - y0;
      const float top = at(y0, x0) + fx * (at(y0, x0 + 1) - at(y0, x0));
      const float bottom = at(y0 + 1, x0) + fx * (at(y0 + 1, x0 + 1) - at(y0 + 1, x0));
      patch[r * n + c] = top + fy * (bottom - top);
    }
}

}  // namespace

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
  // Drawn only when on, so that runs without them keep their random sequence.
  if (photometric && options.jitter()) Jitter(options, rng, dst);
  if (photometric && options.photometric && options.noise > 0) {
    std::normal_distribution<float> g(0.0f, options.noise);
    for (int i = 0; i < n * n; ++i) dst[i] = std::min(255.0f, std::max(0.0f, dst[i] + g(rng)));
  }
  StandardizePatch(dst, static_cast<size_t>(n) * n);
}

}  // namespace geodesc
