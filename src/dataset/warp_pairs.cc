#include "dataset/warp_pairs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>
#include <opencv2/core.hpp>

#include "dataset/match_set_sheet.h"
#include "features/patch_sampler.h"
#include "image/image_io.h"
#include "image/scale_space.h"
#include "matching/homography_io.h"
#include "matching/match_visualization.h"
#include "sfm/similarity.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {

void WarpCorrespondenceOptions::Check() const {
  geodesc::Check(max_distance_px > 0 && max_distance_px <= 8, "warp pairs: distance must be in (0, 8] px");
  geodesc::Check(max_scale_log2 > 0 && max_scale_log2 <= 1, "warp pairs: scale tolerance (log2) must be in (0, 1]");
  geodesc::Check(max_orientation_deg > 0 && max_orientation_deg <= 180,
                 "warp pairs: orientation tolerance must be in (0, 180] degrees");
  geodesc::Check(window_k > 0 && sigma_tilt_deg > 0, "warp pairs: window k and the tilt sigma must be positive");
}

void WarpPairsOptions::Check() const {
  geodesc::Check(!images.empty(), "warp pairs: no images");
  geodesc::Check(warps_per_image >= 1 && warps_per_image <= 100, "warp pairs: warps per image must be in [1, 100]");
  geodesc::Check(max_side >= 64, "warp pairs: the longer side must be at least 64 px");
  geodesc::Check(level_blur > 0 && level_blur <= 4, "warp pairs: level blur must be in (0, 4]");
  geodesc::Check(min_pair_matches >= 2 && max_pair_matches >= min_pair_matches,
                 "warp pairs: a pair needs at least 2 correspondences, and the cap at least the minimum");
  geodesc::Check(max_image_similarity > 0 && max_image_similarity <= 1, "warp pairs: image similarity must be in (0, 1]");
  geodesc::Check(crop_size == 0 || (crop_size >= 32 && crop_size <= 256 && crop_size % 2 == 0),
                 "warp pairs: the crop size must be 0 or even in [32, 256]");
  geodesc::Check(std::isfinite(crop_span) && crop_span >= 1 && crop_span <= 4, "warp pairs: the crop span must be in [1, 4]");
  warp.Check();
  correspondence.Check();
  detector.Check();
}

cv::Matx22d HomographyJacobian(const cv::Mat& H, double x, double y) {
  const cv::Matx33d h = H;
  const double p0 = h(0, 0) * x + h(0, 1) * y + h(0, 2), p1 = h(1, 0) * x + h(1, 1) * y + h(1, 2),
               p2 = h(2, 0) * x + h(2, 1) * y + h(2, 2);
  const double u = p0 / p2, v = p1 / p2;
  return cv::Matx22d((h(0, 0) - u * h(2, 0)) / p2, (h(0, 1) - u * h(2, 1)) / p2, (h(1, 0) - v * h(2, 0)) / p2,
                     (h(1, 1) - v * h(2, 1)) / p2);
}

namespace {

bool Inside(cv::Point2d p, cv::Size size) { return p.x >= 0 && p.y >= 0 && p.x <= size.width - 1 && p.y <= size.height - 1; }

double WrapRadians(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace

std::vector<WarpCorrespondence> WarpCorrespondences(const Keypoints& a, cv::Size size_a, const Keypoints& b,
                                                    cv::Size size_b, const cv::Mat& H,
                                                    const WarpCorrespondenceOptions& options) {
  options.Check();
  Check(H.rows == 3 && H.cols == 3 && H.type() == CV_64F, "warp pairs: H must be 3 x 3 CV_64F");
  // b sorted by x: the candidates of a point are a slice of it.
  std::vector<uint32_t> by_x(b.size());
  std::iota(by_x.begin(), by_x.end(), 0u);
  std::sort(by_x.begin(), by_x.end(), [&](uint32_t i, uint32_t j) { return b[i].x < b[j].x; });
  const double r = options.max_distance_px, max_turn = options.max_orientation_deg * M_PI / 180;
  struct Candidate {
    uint32_t a, b;
    double distance;
    float s_patch;
  };
  std::vector<Candidate> candidates;
  for (uint32_t i = 0; i < a.size(); ++i) {
    const Keypoint& ka = a[i];
    // The patch's square (k sigma, a little larger for the scale tolerance), turned by the
    // keypoint's orientation as the sampler cuts it, inside a and, carried by H, inside b.
    const double half = options.window_k * ka.scale / 2 * std::exp2(options.max_scale_log2);
    const double c = std::cos(ka.orientation), s = std::sin(ka.orientation);
    bool inside = true;
    for (const double dx : {-half, half})
      for (const double dy : {-half, half}) {
        const cv::Point2d corner(ka.x + c * dx - s * dy, ka.y + s * dx + c * dy);
        inside = inside && Inside(corner, size_a) && Inside(ApplyHomography(H, corner.x, corner.y), size_b);
      }
    if (!inside) continue;
    const cv::Point2d p = ApplyHomography(H, ka.x, ka.y);
    const cv::Matx22d J = HomographyJacobian(H, ka.x, ka.y);
    const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
    if (!(det > 0)) continue;  // a fold of the warp: no correspondence
    const double local_scale = std::sqrt(det);
    const cv::Vec2d dir = J * cv::Vec2d(std::cos(ka.orientation), std::sin(ka.orientation));
    const double carried = std::atan2(dir[1], dir[0]);
    auto first = std::lower_bound(by_x.begin(), by_x.end(), p.x - r, [&](uint32_t j, double x) { return b[j].x < x; });
    double best = r * r;
    int64_t best_j = -1;
    for (auto it = first; it != by_x.end() && b[*it].x <= p.x + r; ++it) {
      const Keypoint& kb = b[*it];
      const double d2 = (kb.x - p.x) * (kb.x - p.x) + (kb.y - p.y) * (kb.y - p.y);
      if (d2 > best) continue;
      if (std::abs(std::log2(kb.scale / (ka.scale * local_scale))) > options.max_scale_log2) continue;
      if (std::abs(WrapRadians(kb.orientation - carried)) > max_turn) continue;
      best = d2;
      best_j = *it;
    }
    if (best_j < 0) continue;
    cv::Matx21d w;
    cv::Matx22d u, vt;
    cv::SVD::compute(J, w, u, vt);
    const double tilt = std::acos(std::clamp(w(1) / w(0), 0.0, 1.0)) * 180 / M_PI;
    candidates.push_back(
        {i, static_cast<uint32_t>(best_j), best, static_cast<float>(AngleGaussian(tilt, options.sigma_tilt_deg))});
  }
  // One-to-one: the nearest a keeps a contested b.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& x, const Candidate& y) { return x.distance < y.distance; });
  std::vector<bool> taken(b.size(), false);
  std::vector<WarpCorrespondence> out;
  for (const Candidate& c : candidates) {
    if (taken[c.b]) continue;
    taken[c.b] = true;
    out.push_back({c.a, c.b, c.s_patch});
  }
  std::sort(out.begin(), out.end(), [](const WarpCorrespondence& x, const WarpCorrespondence& y) { return x.a < y.a; });
  return out;
}

namespace {

// Raw uint8 patches of `kps` in `gray`, with the extraction's sampler, and
// their wide crops appended to `crops` (none when `wide` is null).
std::vector<uint8_t> CutPatches(const cv::Mat& gray, const Keypoints& kps, const PatchSamplerOptions& sampler,
                                const PatchSamplerOptions* wide, std::vector<uint8_t>* crops) {
  if (kps.empty()) return {};
  const double finest = wide ? std::min(wide->level_blur, sampler.level_blur) : sampler.level_blur;
  ScaleSpace ss(gray, MinScale(kps) * finest, SampledBlur(MaxScale(kps), sampler));
  std::vector<float> raw(kps.size() * sampler.patch_size * sampler.patch_size);
  SamplePatches(ss, kps, sampler, raw.data());
  if (wide) {
    std::vector<float> w(kps.size() * wide->patch_size * wide->patch_size);
    SamplePatches(ss, kps, *wide, w.data());
    const std::vector<uint8_t> u8 = PatchesToU8(w.data(), kps.size(), wide->patch_size);
    crops->insert(crops->end(), u8.begin(), u8.end());
  }
  return PatchesToU8(raw.data(), kps.size(), sampler.patch_size);
}

PatchGeometry GeometryOf(const cv::Matx22d& plane, const Keypoint& kp) {
  PatchGeometry g{};  // surface_variation 0: the photo is a plane
  for (int e = 0; e < 4; ++e) g.plane[e] = static_cast<float>(plane(e / 2, e % 2));
  const PatchFrame f = ScaledKeypointFrame(kp);
  g.frame[0] = f.a;
  g.frame[1] = f.b;
  g.frame[2] = f.c;
  g.frame[3] = f.d;
  return g;
}

}  // namespace

WarpPairs MakeWarpPairs(const WarpPairsOptions& options, const ProgressCallback& progress) {
  options.Check();
  Timer timer;
  WarpPairs out;
  SceneDataset& d = out.dataset;
  d.name = options.name;
  d.window_k = options.correspondence.window_k;
  d.level_blur = options.level_blur;
  PatchSamplerOptions sampler;
  sampler.window_k = d.window_k;
  sampler.level_blur = options.level_blur;
  d.crop_size = options.crop_size;
  d.crop_span = options.crop_size > 0 ? options.crop_span : 0;
  const PatchSamplerOptions wide_sampler =
      WideCropSampler(sampler, options.crop_size > 0 ? options.crop_size : 32, options.crop_span);
  d.crop_blur = options.crop_size > 0 ? wide_sampler.level_blur : 0;
  const PatchSamplerOptions* wide = options.crop_size > 0 ? &wide_sampler : nullptr;
  size_t left_out = 0, too_similar = 0, correspondences = 0, done = 0;
  double sum_s_image = 0;
  const size_t total = options.images.size() * options.warps_per_image;
  uint32_t next_point = 0;
  for (size_t i = 0; i < options.images.size(); ++i) {
    const cv::Mat gray = LimitImageSide(LoadGrayImage(options.images[i], 32), options.max_side);
    const Keypoints a = DetectSiftKeypoints(gray, options.detector);
    std::vector<std::vector<WarpCorrespondence>> per_warp;
    std::vector<Keypoints> b_keypoints;
    std::vector<cv::Mat> b_images, b_homographies;
    std::vector<int32_t> a_point(a.size(), -1);  // a keypoint -> its point, when any warp keeps it
    for (int w = 0; w < options.warps_per_image; ++w) {
      // Seeds per photo and warp, as `eval ratio --synthetic` does: the same pairs in any order.
      const uint64_t seed = options.seed * 1000003ULL + i * 101ULL + static_cast<uint64_t>(w);
      SyntheticPair pair = MakeSyntheticPair(gray, options.warp, seed);
      Keypoints b = DetectSiftKeypoints(pair.b, options.detector);
      std::vector<WarpCorrespondence> c =
          WarpCorrespondences(a, gray.size(), b, pair.b.size(), pair.H, options.correspondence);
      if (progress) progress(++done, total);
      if (c.size() < options.min_pair_matches) {
        ++left_out;
        continue;
      }
      if (c.size() > options.max_pair_matches) {
        std::mt19937_64 rng(seed);
        std::shuffle(c.begin(), c.end(), rng);
        c.resize(options.max_pair_matches);
        std::sort(c.begin(), c.end(), [](const WarpCorrespondence& x, const WarpCorrespondence& y) { return x.a < y.a; });
      }
      for (const WarpCorrespondence& k : c)
        if (a_point[k.a] < 0) a_point[k.a] = static_cast<int32_t>(next_point++);
      per_warp.push_back(std::move(c));
      b_keypoints.push_back(std::move(b));
      b_images.push_back(std::move(pair.b));
      b_homographies.push_back(pair.H);
    }
    if (per_warp.empty()) continue;
    // The photo's kept keypoints once, whatever warps share them.
    const uint32_t image_a = static_cast<uint32_t>(d.images.size());
    const std::string photo = std::filesystem::path(options.images[i]).filename().string();
    d.images.push_back(photo);
    Keypoints kept;
    std::vector<uint32_t> a_record(a.size(), 0);
    for (size_t k = 0; k < a.size(); ++k)
      if (a_point[k] >= 0) {
        a_record[k] = static_cast<uint32_t>(d.records.size() + kept.size());
        kept.push_back(a[k]);
      }
    const std::vector<uint8_t> pa = CutPatches(gray, kept, sampler, wide, &out.crops);
    out.pixels.insert(out.pixels.end(), pa.begin(), pa.end());
    for (size_t k = 0; k < a.size(); ++k)
      if (a_point[k] >= 0) {
        d.records.push_back({image_a, static_cast<uint32_t>(a_point[k]), a[k].x, a[k].y, a[k].scale, a[k].orientation});
        d.geometry.push_back(GeometryOf(cv::Matx22d::eye(), a[k]));
      }
    for (size_t w = 0; w < per_warp.size(); ++w) {
      const uint32_t image_b = static_cast<uint32_t>(d.images.size());
      d.images.push_back(photo + "#warp" + std::to_string(w + 1));
      Keypoints kb;
      for (const WarpCorrespondence& k : per_warp[w]) kb.push_back(b_keypoints[w][k.b]);
      const std::vector<uint8_t> pb = CutPatches(b_images[w], kb, sampler, wide, &out.crops);
      out.pixels.insert(out.pixels.end(), pb.begin(), pb.end());
      ImagePairSet set;
      set.image_a = image_a;
      set.image_b = image_b;
      double sum = 0;
      for (size_t j = 0; j < per_warp[w].size(); ++j) {
        const WarpCorrespondence& k = per_warp[w][j];
        const uint32_t record_b = static_cast<uint32_t>(d.records.size());
        d.records.push_back({image_b, static_cast<uint32_t>(a_point[k.a]), kb[j].x, kb[j].y, kb[j].scale,
                             kb[j].orientation});
        d.geometry.push_back(GeometryOf(HomographyJacobian(b_homographies[w], a[k.a].x, a[k.a].y), kb[j]));
        set.correspondences.push_back({a_record[k.a], record_b, k.s_patch});
        sum += k.s_patch;
      }
      set.s_image = static_cast<float>(sum / per_warp[w].size());
      set.too_similar = set.s_image > options.max_image_similarity;
      too_similar += set.too_similar;
      sum_s_image += set.s_image;
      correspondences += set.correspondences.size();
      d.pairs.push_back(std::move(set));
    }
  }
  nlohmann::json& s = out.summary;
  s["scene"] = d.name;
  s["photos"] = options.images.size();
  s["warps_per_image"] = options.warps_per_image;
  s["max_corner_shift"] = options.warp.max_corner_shift;
  s["pairs"] = d.pairs.size();
  s["pairs_left_out"] = left_out;
  s["pairs_above_similarity"] = too_similar;
  s["max_image_similarity"] = options.max_image_similarity;
  s["mean_s_image"] = d.pairs.empty() ? 0.0 : sum_s_image / d.pairs.size();
  s["patches"] = d.records.size();
  s["tracks"] = next_point;
  s["correspondences"] = correspondences;
  s["window_k"] = d.window_k;
  s["level_blur"] = d.level_blur;
  s["crop_size"] = options.crop_size;
  s["crop_span"] = d.crop_span;
  s["seconds"] = timer.Seconds();
  return out;
}

void WriteWarpPairs(const WarpPairs& pairs, const std::string& dir) {
  Check(!pairs.dataset.pairs.empty(), dir + ": no warp kept enough correspondences; nothing to write");
  std::filesystem::create_directories(dir);
  std::filesystem::remove(std::filesystem::path(dir) / "summary.json");  // incomplete until written again
  WriteSceneDataset(dir, pairs.dataset, pairs.pixels, pairs.crops);
  std::mt19937_64 rng(1);
  WriteImageAtomic((std::filesystem::path(dir) / "match_sets.png").string(),
                   MatchSetSheet(pairs.dataset, pairs.pixels, rng));
  WriteFileAtomic((std::filesystem::path(dir) / "summary.json").string(), pairs.summary.dump(2) + "\n");
}

}  // namespace geodesc
