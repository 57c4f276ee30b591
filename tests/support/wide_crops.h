// Checks of the wide crops (crops.bin) against the 32x32 patches: a crop of
// side S over crop_span windows holds the patch's window in its centre,
// S / crop_span pixels across, so resampled there it must give the patch back.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace geodesc::testing {

// The Gaussian (in crop pixels) that takes a crop cut at crop_blur to the
// patches' level_blur (both in keypoint sigmas): the crops are sharper.
inline double CropToPatchBlurPx(double level_blur, double crop_blur, double window_k, double span, int size) {
  const double sigma_per_px = window_k * span / size;
  return std::sqrt(std::max(0.0, level_blur * level_blur - crop_blur * crop_blur)) / sigma_per_px;
}

// The crop blurred by `sigma_px` crop pixels (none for 0), rounded back to uint8.
inline std::vector<uint8_t> BlurredCrop(const uint8_t* crop, int size, double sigma_px) {
  cv::Mat in(size, size, CV_8U, const_cast<uint8_t*>(crop)), out;
  if (sigma_px > 0)
    cv::GaussianBlur(in, out, cv::Size(), sigma_px, sigma_px, cv::BORDER_REPLICATE);
  else
    out = in.clone();
  return std::vector<uint8_t>(out.data, out.data + static_cast<size_t>(size) * size);
}

// The crop sampled bilinearly on the patch's 32x32 grid, shifted by (dx, dy)
// crop pixels: patch pixel c lies (c - 16) / 16 half-windows from the
// keypoint, which is crop pixel S / 2 + (c - 16) S / (32 span).
inline std::vector<float> CropOnPatchGrid(const uint8_t* crop, int size, double span, double dx = 0, double dy = 0) {
  std::vector<float> out(32 * 32);
  auto at = [&](int x, int y) {
    return static_cast<float>(crop[std::clamp(y, 0, size - 1) * size + std::clamp(x, 0, size - 1)]);
  };
  for (int r = 0; r < 32; ++r)
    for (int c = 0; c < 32; ++c) {
      const double x = size / 2.0 + (c - 16) * size / (32 * span) + dx;
      const double y = size / 2.0 + (r - 16) * size / (32 * span) + dy;
      const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
      const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
      const float top = at(x0, y0) + fx * (at(x0 + 1, y0) - at(x0, y0));
      const float bottom = at(x0, y0 + 1) + fx * (at(x0 + 1, y0 + 1) - at(x0, y0 + 1));
      out[r * 32 + c] = top + fy * (bottom - top);
    }
  return out;
}

inline double MeanAbsDifference(const uint8_t* patch, const std::vector<float>& resampled) {
  double sum = 0;
  for (size_t i = 0; i < resampled.size(); ++i) sum += std::abs(patch[i] - resampled[i]);
  return sum / resampled.size();
}

// Mean over patches of how far each crop is from its patch: resampled as it
// should be (`centred`), shifted by `shift` crop pixels (`shifted`, the nearest
// of four directions) and at a span `factor` too large or small (`rescaled`,
// the nearer): a crop off centre or at another scale shows as centred not far
// below the other two. Each crop is first blurred by `blur_px` crop pixels
// (CropToPatchBlurPx) to the patches' blur.
struct CropAgreement {
  double centred = 0, shifted = 0, rescaled = 0;
};
inline CropAgreement MeasureCropAgreement(const std::vector<const uint8_t*>& patches,
                                          const std::vector<const uint8_t*>& crops, int size, double span,
                                          double shift, double factor, double blur_px = 0) {
  CropAgreement a;
  for (size_t i = 0; i < patches.size(); ++i) {
    const std::vector<uint8_t> blurred = BlurredCrop(crops[i], size, blur_px);
    const uint8_t* crop = blurred.data();
    a.centred += MeanAbsDifference(patches[i], CropOnPatchGrid(crop, size, span));
    double nearest = 1e9;
    for (const auto& [dx, dy] : {std::pair{shift, 0.0}, {-shift, 0.0}, {0.0, shift}, {0.0, -shift}})
      nearest = std::min(nearest, MeanAbsDifference(patches[i], CropOnPatchGrid(crop, size, span, dx, dy)));
    a.shifted += nearest;
    a.rescaled += std::min(MeanAbsDifference(patches[i], CropOnPatchGrid(crop, size, span * factor)),
                           MeanAbsDifference(patches[i], CropOnPatchGrid(crop, size, span / factor)));
  }
  a.centred /= patches.size();
  a.shifted /= patches.size();
  a.rescaled /= patches.size();
  return a;
}

}  // namespace geodesc::testing
