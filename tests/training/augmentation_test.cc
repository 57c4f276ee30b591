// The training augmentation: geometric transforms, photometric changes, noise.
#include "training/augmentation.h"

#include <gtest/gtest.h>

#include <vector>

#include "features/patch_sampler.h"
#include "util/error.h"

namespace geodesc {
namespace {

std::vector<uint8_t> Ramp() {
  std::vector<uint8_t> p(1024);
  for (int r = 0; r < 32; ++r)
    for (int c = 0; c < 32; ++c) p[r * 32 + c] = static_cast<uint8_t>(3 * r + 5 * c);
  return p;
}

std::vector<float> Augment(const std::vector<uint8_t>& src, int transform, const AugmentationOptions& o,
                           bool photometric, std::mt19937_64& rng) {
  std::vector<float> out(1024);
  AugmentPatch(src.data(), transform, o, photometric, rng, out.data());
  return out;
}

TEST(Augmentation, TransformsAreFlipsAndQuarterTurns) {
  const std::vector<uint8_t> src = Ramp();
  std::mt19937_64 rng(1);
  AugmentationOptions o;
  std::vector<float> plain(src.begin(), src.end());
  StandardizePatch(plain.data(), 1024);
  EXPECT_EQ(Augment(src, 0, o, false, rng), plain);
  // One quarter turn: output (r, c) is source (31 - c, r).
  const std::vector<float> turned = Augment(src, 2, o, false, rng);
  for (int r = 0; r < 32; ++r)
    for (int c = 0; c < 32; ++c) EXPECT_FLOAT_EQ(turned[r * 32 + c], plain[(31 - c) * 32 + r]);
  // Flip: output (r, c) is source (r, 31 - c).
  const std::vector<float> flipped = Augment(src, 1, o, false, rng);
  for (int r = 0; r < 32; ++r)
    for (int c = 0; c < 32; ++c) EXPECT_FLOAT_EQ(flipped[r * 32 + c], plain[r * 32 + 31 - c]);
}

TEST(Augmentation, NoiseIsDrawnOnlyWhenOn) {
  const std::vector<uint8_t> src = Ramp();
  AugmentationOptions o;
  std::mt19937_64 a(7), b(7);
  const std::vector<float> quiet = Augment(src, 0, o, true, a);
  o.noise = 8;
  const std::vector<float> noisy = Augment(src, 0, o, true, b);
  EXPECT_NE(quiet, noisy);
  // Without noise the generator moved by the three photometric draws only, so
  // configurations written before the option keep their random sequence.
  std::mt19937_64 c(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < 3; ++i) u(c);
  EXPECT_EQ(a(), c());
}

TEST(Augmentation, StrengthsAreChecked) {
  AugmentationOptions o;
  EXPECT_NO_THROW(o.Check());
  o.contrast = 1.5f;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.noise = -1;
  EXPECT_THROW(o.Check(), Error);
}

TEST(Augmentation, JitterMovesEachPatchOnItsOwnAndAShiftIsAShift) {
  const std::vector<uint8_t> src = Ramp();
  AugmentationOptions o;
  o.photometric = false;
  o.jitter_shift = 2;
  std::mt19937_64 rng(3);
  const std::vector<float> a = Augment(src, 0, o, true, rng), b = Augment(src, 0, o, true, rng);
  EXPECT_NE(a, b);  // two draws, two warps
  // Bilinear resampling of a ramp is exact, and a pure shift keeps it a ramp
  // of the same direction inside the replicated rim: equal steps along rows.
  for (const std::vector<float>* p : {&a, &b}) {
    const float step = (*p)[4 * 32 + 5] - (*p)[4 * 32 + 4];
    EXPECT_GT(step, 0.0f);
    for (int r = 4; r < 28; ++r)
      for (int c = 4; c < 27; ++c) EXPECT_NEAR((*p)[r * 32 + c + 1] - (*p)[r * 32 + c], step, 1e-4);
  }
  // Off (the default), nothing is drawn and the patch is the plain one.
  AugmentationOptions off;
  off.photometric = false;
  std::mt19937_64 x(4), y(4);
  EXPECT_EQ(Augment(src, 0, off, true, x), Augment(src, 0, off, false, y));
  EXPECT_EQ(x(), y());
  o.jitter_rotation = 200;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace geodesc
