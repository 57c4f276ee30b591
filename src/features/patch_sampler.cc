#include "features/patch_sampler.h"

#include <algorithm>
#include <cmath>
#include <immintrin.h>
// GCC 12 reports the deliberately undefined pass-through operand inside its own
// AVX-512 intrinsics (_mm512_undefined_epi32) as maybe-uninitialized.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "util/cpu_features.h"
#include "util/error.h"

namespace geodesc {

void PatchSamplerOptions::Check() const {
  geodesc::Check(patch_size >= 4 && patch_size <= 256, "patch size must be in [4, 256]");
  geodesc::Check(window_k > 0 && std::isfinite(window_k), "window factor k must be positive");
  geodesc::Check(level_blur > 0 && level_blur <= 4, "patch level blur must be in (0, 4] keypoint sigmas");
}

namespace {

// Bilinear sample with border replication; (x, y) in level pixels.
inline float Bilinear(const cv::Mat& img, float x, float y) {
  const int w = img.cols, h = img.rows;
  x = std::min(std::max(x, 0.0f), static_cast<float>(w - 1));
  y = std::min(std::max(y, 0.0f), static_cast<float>(h - 1));
  int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  float fx = x - x0, fy = y - y0;
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y1);
  float top = r0[x0] + fx * (r0[x1] - r0[x0]);
  float bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
  return top + fy * (bottom - top);
}

// Bilinear sample without bounds checks, for points known to be inside.
inline float BilinearInside(const float* data, size_t stride, float x, float y) {
  int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  float fx = x - x0, fy = y - y0;
  const float* r0 = data + static_cast<size_t>(y0) * stride + x0;
  const float* r1 = r0 + stride;
  float top = r0[0] + fx * (r0[1] - r0[0]);
  float bottom = r1[0] + fx * (r1[1] - r1[0]);
  return top + fy * (bottom - top);
}

// Left and right neighbours of the 16 samples at flat offsets `i` of `data`.
GEODESC_TARGET_AVX512 inline void GatherPairs16(const float* data, __m512i i, __m512* left, __m512* right) {
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i odd = _mm512_add_epi32(even, _mm512_set1_epi32(1));
  const __m512 lo = _mm512_castsi512_ps(_mm512_i32gather_epi64(_mm512_castsi512_si256(i), data, 4));
  const __m512 hi = _mm512_castsi512_ps(_mm512_i32gather_epi64(_mm512_extracti64x4_epi64(i, 1), data, 4));
  *left = _mm512_permutex2var_ps(lo, even, hi);
  *right = _mm512_permutex2var_ps(lo, odd, hi);
}

// One row of `size` (a multiple of 16) samples along (x0, y0) + col * (dx, dy),
// all inside the level, 16 at a time. Each bilinear sample needs two adjacent
// floats from two rows, so one 64-bit gather lane fetches a left/right pair:
// four 8-lane gathers per 16 samples instead of four 16-lane ones (gathers cost
// per lane), then the pairs are split into left and right values.
GEODESC_TARGET_AVX512 void SampleRowInside16(const float* data, size_t stride, float x0, float y0, float dx, float dy,
                                             int size, float* out) {
  const __m512 iota = _mm512_setr_ps(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i vstride = _mm512_set1_epi32(static_cast<int>(stride));
  for (int col = 0; col < size; col += 16) {
    const __m512 c = _mm512_add_ps(iota, _mm512_set1_ps(static_cast<float>(col)));
    const __m512 x = _mm512_fmadd_ps(c, _mm512_set1_ps(dx), _mm512_set1_ps(x0));
    const __m512 y = _mm512_fmadd_ps(c, _mm512_set1_ps(dy), _mm512_set1_ps(y0));
    const __m512i xi = _mm512_cvttps_epi32(x), yi = _mm512_cvttps_epi32(y);  // >= 0 inside: trunc = floor
    const __m512 fx = _mm512_sub_ps(x, _mm512_cvtepi32_ps(xi)), fy = _mm512_sub_ps(y, _mm512_cvtepi32_ps(yi));
    const __m512i i00 = _mm512_add_epi32(_mm512_mullo_epi32(yi, vstride), xi);
    __m512 p00, p01, p10, p11;
    GatherPairs16(data, i00, &p00, &p01);
    GatherPairs16(data, _mm512_add_epi32(i00, vstride), &p10, &p11);
    const __m512 top = _mm512_fmadd_ps(fx, _mm512_sub_ps(p01, p00), p00);
    const __m512 bottom = _mm512_fmadd_ps(fx, _mm512_sub_ps(p11, p10), p10);
    _mm512_storeu_ps(out + col, _mm512_fmadd_ps(fy, _mm512_sub_ps(bottom, top), top));
  }
}

void SampleOne(const ScaleSpace& ss, const Keypoint& kp, int size, double k, double blur, bool simd, float* out) {
  // Callers standardise in place afterwards if asked to: see SamplePatches.
  const ScaleLevel& level = ss.level(ss.NearestLevel(kp.scale * blur));
  const float inv_step = 1.0f / static_cast<float>(level.step);
  const float half = static_cast<float>(k * kp.scale / 2.0) * inv_step;  // k sigma / 2, level px
  const PatchFrame f = KeypointFrame(kp);
  const float a = f.a * half, b = f.b * half, c = f.c * half, d = f.d * half;
  const float cx = kp.x * inv_step, cy = kp.y * inv_step;
  const float du = 2.0f / static_cast<float>(size);
  const float dx = a * du, dy = c * du;  // one output column: the frame's u axis
  // The grid's extent around the centre: the frame's corners (+-1, +-1).
  const float reach_x = std::abs(a) + std::abs(b) + 1.0f, reach_y = std::abs(c) + std::abs(d) + 1.0f;
  const bool inside = cx - reach_x >= 0 && cy - reach_y >= 0 && cx + reach_x < level.image.cols - 1 &&
                      cy + reach_y < level.image.rows - 1;
  const float* data = level.image.ptr<float>();
  const size_t stride = level.image.step1();
  // 32-bit gather offsets: levels up to 2^31 floats (an 8 GB level).
  simd = simd && inside && size % 16 == 0 && level.image.total() < (size_t{1} << 31);
  for (int r = 0; r < size; ++r) {
    const float v = -1.0f + du * r;
    // Row start (u = -1) of the grid; columns step by (dx, dy).
    float x = cx - a + b * v;
    float y = cy - c + d * v;
    float* row = out + static_cast<size_t>(r) * size;
    if (simd) {
      SampleRowInside16(data, stride, x, y, dx, dy, size, row);
      continue;
    }
    if (inside) {
      for (int col = 0; col < size; ++col, x += dx, y += dy) row[col] = BilinearInside(data, stride, x, y);
    } else {
      for (int col = 0; col < size; ++col, x += dx, y += dy) row[col] = Bilinear(level.image, x, y);
    }
  }
}

}  // namespace

PatchFrame KeypointFrame(const Keypoint& kp) {
  PatchFrame f;
  if (!kp.HasAffineShape()) {  // the paper's crop, exactly as before affine shapes
    f.a = f.d = std::cos(kp.orientation);
    f.c = std::sin(kp.orientation);
    f.b = -f.c;
    return f;
  }
  const double sxx = kp.shape_xx, sxy = kp.shape_xy, syy = kp.shape_yy;
  const double cs = std::cos(kp.orientation), sn = std::sin(kp.orientation);
  // S^-1 (cos, sin) up to the positive factor 1 / det S.
  const double phi = std::atan2(-sxy * cs + sxx * sn, syy * cs - sxy * sn);
  const double rc = std::cos(phi), rs = std::sin(phi);
  f.a = static_cast<float>(sxx * rc + sxy * rs);
  f.b = static_cast<float>(-sxx * rs + sxy * rc);
  f.c = static_cast<float>(sxy * rc + syy * rs);
  f.d = static_cast<float>(-sxy * rs + syy * rc);
  return f;
}

PatchFrame ScaledKeypointFrame(const Keypoint& kp) {
  const PatchFrame f = KeypointFrame(kp);
  return {kp.scale * f.a, kp.scale * f.b, kp.scale * f.c, kp.scale * f.d};
}

void SetKeypointFrame(const PatchFrame& f, Keypoint* kp) {
  const double a = f.a, b = f.b, c = f.c, d = f.d;
  const double det = a * d - b * c;
  Check(std::isfinite(det) && det > 0, "keypoint frame must have a positive determinant");
  const double scale = std::sqrt(det);
  // P = sqrt(A A^T) / scale: for a symmetric positive 2x2 M,
  // sqrt(M) = (M + sqrt(det M) I) / sqrt(trace M + 2 sqrt(det M)), and det(A A^T) = det^2.
  const double mxx = a * a + b * b, mxy = a * c + b * d, myy = c * c + d * d;
  const double norm = std::sqrt(mxx + myy + 2 * det) * scale;
  kp->scale = static_cast<float>(scale);
  kp->orientation = static_cast<float>(std::atan2(c, a));
  kp->shape_xx = static_cast<float>((mxx + det) / norm);
  kp->shape_xy = static_cast<float>(mxy / norm);
  kp->shape_yy = static_cast<float>((myy + det) / norm);
  // A similarity frame is stored as the paper's circle (HasAffineShape false).
  if (std::abs(kp->shape_xx - 1) < 1e-6f && std::abs(kp->shape_xy) < 1e-6f && std::abs(kp->shape_yy - 1) < 1e-6f)
    kp->shape_xx = kp->shape_yy = 1, kp->shape_xy = 0;
}

// Sums in 16 float lanes, which the compiler turns into vector adds: one
// double accumulator is a chain of dependent adds (~4 cycles per pixel, which
// made standardising cost half as much as sampling). Each lane adds at most
// area / 16 values of at most 255, far inside float precision.
void StandardizePatch(float* p, size_t area) {
  constexpr size_t kLanes = 16;
  const size_t body = area - area % kLanes;
  float lanes[kLanes] = {};
  for (size_t j = 0; j < body; j += kLanes)
    for (size_t l = 0; l < kLanes; ++l) lanes[l] += p[j + l];
  double sum = 0;
  for (size_t l = 0; l < kLanes; ++l) sum += lanes[l];
  for (size_t j = body; j < area; ++j) sum += p[j];
  const float m = static_cast<float>(sum / area);
  float squares[kLanes] = {};
  for (size_t j = 0; j < body; j += kLanes)
    for (size_t l = 0; l < kLanes; ++l) squares[l] += (p[j + l] - m) * (p[j + l] - m);
  double sum2 = 0;
  for (size_t l = 0; l < kLanes; ++l) sum2 += squares[l];
  for (size_t j = body; j < area; ++j) sum2 += (p[j] - m) * (p[j] - m);
  const float inv = static_cast<float>(1.0 / (std::sqrt(sum2 / area) + 1e-8));
  for (size_t j = 0; j < area; ++j) p[j] = (p[j] - m) * inv;
}

void SamplePatches(const ScaleSpace& scale_space, const Keypoints& keypoints,
                   const PatchSamplerOptions& options, float* out) {
  options.Check();
  const int size = options.patch_size;
  const long n = static_cast<long>(keypoints.size());
  // Visit keypoints by level and row, not in their given (scale) order: the
  // levels of a large image do not fit in cache, and random rows cost a
  // memory round trip each.
  std::vector<std::pair<int64_t, uint32_t>> order(keypoints.size());
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const Keypoint& kp = keypoints[i];
    int64_t key = (int64_t{scale_space.NearestLevel(SampledBlur(kp.scale, options))} << 40) |
                  (static_cast<int64_t>(std::max(0.0f, kp.y)) << 20) | static_cast<int64_t>(std::max(0.0f, kp.x));
    order[i] = {key, static_cast<uint32_t>(i)};
  }
  std::sort(order.begin(), order.end());
  const bool simd = options.simd && HasAvx512Kernels(HostCpu());
#pragma omp parallel for schedule(static)
  for (long k = 0; k < n; ++k) {
    const size_t i = order[static_cast<size_t>(k)].second;
    float* dst = out + i * size * size;
    if (options.standardize) {
      float local[256 * 256];  // the patch while it is still in cache
      const size_t area = static_cast<size_t>(size) * size;
      SampleOne(scale_space, keypoints[i], size, options.window_k, options.level_blur, simd, local);
      StandardizePatch(local, area);
      std::copy(local, local + area, dst);
    } else {
      SampleOne(scale_space, keypoints[i], size, options.window_k, options.level_blur, simd, dst);
    }
  }
}

PatchSamplerOptions WideCropSampler(const PatchSamplerOptions& patch, int size, double span) {
  geodesc::Check(size > 0 && std::isfinite(span) && span > 0, "wide crops need a positive size and span");
  PatchSamplerOptions o = patch;
  o.patch_size = size;
  o.window_k = patch.window_k * span;
  o.level_blur = 0.75 * o.window_k / size;
  return o;
}

double MaxScale(const Keypoints& keypoints) {
  double m = 0;
  for (const Keypoint& kp : keypoints) m = std::max(m, static_cast<double>(kp.scale));
  return m;
}

double MinScale(const Keypoints& keypoints) {
  if (keypoints.empty()) return 0;
  double m = keypoints.front().scale;
  for (const Keypoint& kp : keypoints) m = std::min(m, static_cast<double>(kp.scale));
  return m;
}

void StandardizePatches(float* patches, size_t count, int patch_size) {
  const size_t area = static_cast<size_t>(patch_size) * patch_size;
#pragma omp parallel for schedule(static)
  for (long i = 0; i < static_cast<long>(count); ++i) StandardizePatch(patches + static_cast<size_t>(i) * area, area);
}

std::vector<uint8_t> PatchesToU8(const float* patches, size_t count, int patch_size) {
  const size_t total = count * static_cast<size_t>(patch_size) * patch_size;
  std::vector<uint8_t> out(total);
  for (size_t i = 0; i < total; ++i) {
    out[i] = static_cast<uint8_t>(std::min(255.0f, std::max(0.0f, std::round(patches[i]))));
  }
  return out;
}

}  // namespace geodesc
