// Summary statistics over samples (benchmark timings, per-image errors,
// per-sequence scores): one definition so that every report means the same.
#pragma once

#include <algorithm>
#include <vector>

namespace geodesc {

// Arithmetic mean; 0 for no samples.
inline double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// Median (the mean of the two middle samples for an even count); 0 for no
// samples. Takes a copy: nth_element reorders it.
inline double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
  return m;
}

}  // namespace geodesc
