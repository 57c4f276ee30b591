#include "features/patch_sharpness.h"

#include <vector>

#include "features/patch_sampler.h"
#include "util/error.h"

namespace geodesc {

double PatchSharpness(const uint8_t* patch, int size) {
  Check(size >= 3, "patch sharpness: the patch must be at least 3 x 3");
  const size_t area = static_cast<size_t>(size) * static_cast<size_t>(size);
  std::vector<float> p(patch, patch + area);
  float lo = p[0], hi = p[0];
  for (float v : p) lo = std::min(lo, v), hi = std::max(hi, v);
  if (lo == hi) return 0;
  StandardizePatch(p.data(), area);
  double sum = 0;
  auto at = [&](int y, int x) { return static_cast<double>(p[static_cast<size_t>(y * size + x)]); };
  for (int y = 1; y < size - 1; ++y)
    for (int x = 1; x < size - 1; ++x) {
      const double l = at(y - 1, x) + at(y + 1, x) + at(y, x - 1) + at(y, x + 1) - 4 * at(y, x);
      sum += l * l;
    }
  return sum / ((size - 2) * (size - 2));
}

}  // namespace geodesc
