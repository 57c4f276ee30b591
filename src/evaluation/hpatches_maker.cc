#include "evaluation/hpatches_maker.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <unordered_map>

#include "evaluation/hpatches_regions.h"
#include "evaluation/patch_orientation.h"
#include "image/image_io.h"
#include "matching/homography_io.h"
#include "util/atomic_file.h"
#include "util/checksum.h"
#include "util/error.h"
#include "util/statistics.h"

namespace geodesc {
namespace fs = std::filesystem;

void HPatchesMakerOptions::Check() const {
  geodesc::Check(max_patches >= 1, "hpatches-make: --max-patches must be at least 1");
  geodesc::Check(region_factor > 0 && min_scale > 0, "hpatches-make: region factor and minimum scale must be positive");
  for (const HPatchesJitter& j : {easy, hard, tough})
    geodesc::Check(j.rotation_deg >= 0 && j.log2_scale >= 0 && j.translation >= 0,
                   "hpatches-make: jitter magnitudes must be non-negative");
}

std::string HPatchesSequenceName(const std::string& source) {
  if (source == "leuven") return "i_leuven";
  if (source == "graf") return "v_graffiti";
  return "v_" + source;
}

namespace {

constexpr int kSide = kHPatchesPatchSize;
constexpr double kCentre = (kSide - 1) / 2.0;  // 32: the centre pixel

// Patch pixel (u, v) -> image point: linear part A and the image point of the patch centre.
struct Frame {
  cv::Matx22d A;
  cv::Point2d centre;
  cv::Matx23d ToAffine() const {
    cv::Point2d t = centre - cv::Point2d(A(0, 0) * kCentre + A(0, 1) * kCentre, A(1, 0) * kCentre + A(1, 1) * kCentre);
    return {A(0, 0), A(0, 1), t.x, A(1, 0), A(1, 1), t.y};
  }
  bool Inside(const cv::Size& size) const {
    cv::Matx23d M = ToAffine();
    for (double u : {0.0, kSide - 1.0})
      for (double v : {0.0, kSide - 1.0}) {
        double x = M(0, 0) * u + M(0, 1) * v + M(0, 2), y = M(1, 0) * u + M(1, 1) * v + M(1, 2);
        if (x < 0 || y < 0 || x > size.width - 1 || y > size.height - 1) return false;
      }
    return true;
  }
};

// Local affine approximation of H at p: the Jacobian.
cv::Matx22d HomographyJacobian(const cv::Mat& H, const cv::Point2d& p) {
  const double* h = H.ptr<double>();
  double w = h[6] * p.x + h[7] * p.y + h[8];
  double u = h[0] * p.x + h[1] * p.y + h[2], v = h[3] * p.x + h[4] * p.y + h[5];
  return {(h[0] * w - u * h[6]) / (w * w), (h[1] * w - u * h[7]) / (w * w),
          (h[3] * w - v * h[6]) / (w * w), (h[4] * w - v * h[7]) / (w * w)};
}

struct Jitter {
  cv::Matx22d J;   // rotation * anisotropic scale, in region units
  cv::Point2d t;   // centre offset, in region half-widths
};

Jitter DrawJitter(const HPatchesJitter& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double th = u(rng) * m.rotation_deg * M_PI / 180.0;
  double sx = std::exp2(u(rng) * m.log2_scale), sy = std::exp2(u(rng) * m.log2_scale);
  double tx = u(rng) * m.translation, ty = u(rng) * m.translation;
  cv::Matx22d R(std::cos(th), -std::sin(th), std::sin(th), std::cos(th));
  return {R * cv::Matx22d(sx, 0, 0, sy), {tx, ty}};
}

// IoU of the unit disc and its jittered image {t + J z : |z| <= 1}, on a grid.
double Overlap(const Jitter& j) {
  constexpr int kGrid = 64;
  constexpr double kExtent = 1.8;
  cv::Matx22d Ji = j.J.inv();
  int both = 0, either = 0;
  for (int a = 0; a < kGrid; ++a)
    for (int b = 0; b < kGrid; ++b) {
      cv::Vec2d z(kExtent * (2.0 * (a + 0.5) / kGrid - 1), kExtent * (2.0 * (b + 0.5) / kGrid - 1));
      cv::Vec2d w = Ji * (z - cv::Vec2d(j.t.x, j.t.y));
      bool in_disc = z.dot(z) <= 1, in_jittered = w.dot(w) <= 1;
      both += in_disc && in_jittered;
      either += in_disc || in_jittered;
    }
  return either ? static_cast<double>(both) / either : 0.0;
}

// Gaussian pyramid: level l pixel x is image pixel x * 2^l (cv::pyrDown).
std::vector<cv::Mat> Pyramid(const cv::Mat& image) {
  std::vector<cv::Mat> p{image};
  while (p.size() < 6 && std::min(p.back().cols, p.back().rows) >= 2 * kSide) {
    cv::Mat d;
    cv::pyrDown(p.back(), d);
    p.push_back(d);
  }
  return p;
}

// Resamples a frame from the pyramid level whose pixel matches the patch
// pixel best (no more than 2x minification at bilinear sampling).
void Sample(const std::vector<cv::Mat>& pyramid, const Frame& f, cv::Mat out) {
  double scale = std::sqrt(std::abs(f.A(0, 0) * f.A(1, 1) - f.A(0, 1) * f.A(1, 0)));
  int level = std::clamp(static_cast<int>(std::floor(std::log2(std::max(scale, 1.0)))), 0,
                         static_cast<int>(pyramid.size()) - 1);
  cv::Matx23d M = f.ToAffine() * (1.0 / std::exp2(level));
  cv::warpAffine(pyramid[static_cast<size_t>(level)], out, cv::Mat(M), cv::Size(kSide, kSide),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
}

// Whether a kept region already covers this one (centre within half its
// sigma, scales within 1.5x): the three detectors often fire on the same blob.
class DuplicateGrid {
 public:
  bool Covered(const DetectedRegion& r) const {
    int cx = Cell(r.x), cy = Cell(r.y);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy) {
        auto it = cells_.find(Key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (const DetectedRegion& k : it->second) {
          double ratio = std::max(k.scale, r.scale) / std::min(k.scale, r.scale);
          double d = std::hypot(k.x - r.x, k.y - r.y);
          if (ratio < 1.5 && d < 0.5 * std::min(k.scale, r.scale)) return true;
        }
      }
    return false;
  }
  void Add(const DetectedRegion& r) { cells_[Key(Cell(r.x), Cell(r.y))].push_back(r); }

 private:
  static constexpr double kCell = 16;  // > 0.5 * the largest sigma (16)
  static int Cell(double v) { return static_cast<int>(std::floor(v / kCell)); }
  // Cells left of or above the image are negative: the shift is done on the
  // unsigned bit pattern (a negative value shifted left is undefined before C++20).
  static uint64_t Key(int x, int y) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(x)) << 32) | static_cast<uint32_t>(y);
  }
  std::unordered_map<uint64_t, std::vector<DetectedRegion>> cells_;
};

}  // namespace

HPatchesSequence MakeHPatchesSequence(const std::string& name, const std::vector<cv::Mat>& images,
                                      const std::vector<cv::Mat>& homographies, const HPatchesMakerOptions& o,
                                      HPatchesMakerStats* stats) {
  o.Check();
  Check(images.size() == 6 && homographies.size() == 5, name + ": needs a reference, 5 targets and 5 homographies");
  for (const cv::Mat& im : images) Check(!im.empty() && im.type() == CV_8UC1, name + ": images must be 8-bit gray");
  HPatchesMakerStats st;
  st.name = name;
  std::vector<std::vector<DetectedRegion>> detected;
  for (RegionDetector d : {RegionDetector::kDoG, RegionDetector::kHessian, RegionDetector::kHarris}) {
    std::vector<DetectedRegion> all = DetectRegions(images[0], d, o.max_per_detector), big;
    for (const DetectedRegion& r : all)
      if (r.scale >= o.min_scale) big.push_back(r);
    st.candidates[static_cast<int>(d)] = big.size();
    detected.push_back(std::move(big));
  }
  const HPatchesJitter* levels[3] = {&o.easy, &o.hard, &o.tough};
  std::mt19937_64 rng(o.seed ^ Fnv1a64(name.data(), name.size()));
  // Frames of the kept regions: [0] ref, [1 + 5 l + t] level l, target t + 1.
  std::vector<std::array<Frame, kHPatchesImageCount>> frames;
  std::vector<double> overlaps[3];
  DuplicateGrid grid;
  std::vector<std::vector<cv::Mat>> pyramids;
  pyramids.reserve(images.size());
  for (const cv::Mat& im : images) pyramids.push_back(Pyramid(im));
  cv::Mat upright_patch(kSide, kSide, CV_8U);
  size_t next[3] = {0, 0, 0};
  // Round robin over the detectors, strongest first, so that each contributes equally.
  for (bool any = true; any && frames.size() < o.max_patches;) {
    any = false;
    for (int d = 0; d < 3 && frames.size() < o.max_patches; ++d) {
      // Advance detector d to its next usable region.
      while (next[d] < detected[d].size()) {
        const DetectedRegion& r = detected[d][next[d]++];
        any = true;
        if (grid.Covered(r)) continue;
        const double s = o.region_factor * r.scale / kCentre;  // image px per patch px
        std::array<Frame, kHPatchesImageCount> f;
        f[0] = {cv::Matx22d(s, 0, 0, s), {r.x, r.y}};
        bool inside = f[0].Inside(images[0].size());
        if (inside && o.oriented) {
          // The patch's x axis along the region's dominant gradient (the release's canonical orientation).
          Sample(pyramids[0], f[0], upright_patch);
          double th = DominantGradientOrientation(upright_patch, kCentre / o.region_factor);
          f[0].A = f[0].A * cv::Matx22d(std::cos(th), -std::sin(th), std::sin(th), std::cos(th));
          inside = f[0].Inside(images[0].size());
        }
        std::vector<Jitter> jitters;
        for (int l = 0; l < 3 && inside; ++l)
          for (int t = 0; t < 5 && inside; ++t) {
            Jitter j = DrawJitter(*levels[l], rng);
            cv::Point2d c(r.x + j.t.x * s * kCentre, r.y + j.t.y * s * kCentre);
            const cv::Mat& H = homographies[static_cast<size_t>(t)];
            f[1 + 5 * static_cast<size_t>(l) + static_cast<size_t>(t)] = {HomographyJacobian(H, c) * (f[0].A * j.J), ApplyHomography(H, c.x, c.y)};
            inside = f[1 + 5 * static_cast<size_t>(l) + static_cast<size_t>(t)].Inside(images[static_cast<size_t>(t) + 1].size());
            jitters.push_back(j);
          }
        if (!inside) continue;
        grid.Add(r);
        frames.push_back(f);
        ++st.kept[d];
        if (frames.size() <= 300)
          for (size_t k = 0; k < jitters.size(); ++k) overlaps[k / 5].push_back(Overlap(jitters[k]));
        break;
      }
    }
  }
  Check(!frames.empty(), name + ": no detected region stays inside all six images");
  HPatchesSequence seq;
  seq.name = name;
  for (int type = 0; type < kHPatchesImageCount; ++type) {
    const int source = type == 0 ? 0 : 1 + (type - 1) % 5;
    cv::Mat column(static_cast<int>(frames.size()) * kSide, kSide, CV_8U);
    cv::parallel_for_(cv::Range(0, static_cast<int>(frames.size())), [&](const cv::Range& range) {
      for (int k = range.start; k < range.end; ++k)
        Sample(pyramids[static_cast<size_t>(source)], frames[static_cast<size_t>(k)][static_cast<size_t>(type)],
               column.rowRange(k * kSide, (k + 1) * kSide));
    });
    seq.images.push_back(column);
  }
  st.patches = frames.size();
  for (int l = 0; l < 3; ++l) st.median_overlap[l] = Median(overlaps[l]);
  if (stats) *stats = st;
  return seq;
}

namespace {

std::string FindImage(const fs::path& dir, int n) {
  std::string stem = "img" + std::to_string(n);
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().stem() == stem && HasImageExtension(e.path().string()))
      found.push_back(e.path().string());
  std::sort(found.begin(), found.end());
  Check(!found.empty(), dir.string() + ": missing " + stem + " (expected img1..img6 and H1to2p..H1to6p)");
  return found[0];
}

std::string FindHomography(const fs::path& dir, int n) {
  std::string stem = "H1to" + std::to_string(n) + "p";
  for (const char* ext : {".xml", ".yml", ".yaml", ""})
    if (fs::is_regular_file(dir / (stem + ext))) return (dir / (stem + ext)).string();
  throw Error(dir.string() + ": missing homography " + stem + " (.xml or the plain-text Oxford file)");
}

}  // namespace

std::vector<HPatchesMakerStats> MakeHPatchesFromSequences(const std::string& sequences_dir,
                                                          const std::string& out_root,
                                                          const HPatchesMakerOptions& o,
                                                          const ProgressCallback& progress) {
  o.Check();
  std::error_code ec;
  Check(fs::is_directory(sequences_dir, ec), sequences_dir + ": no such directory (expected image sequences, e.g. ../shared/data/eval/oxford)");
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(sequences_dir))
    if (e.is_directory()) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  Check(!dirs.empty(), sequences_dir + ": no sequence folders (each with img1..img6 and H1to2p..H1to6p)");
  // Check every sequence before writing anything.
  for (const fs::path& d : dirs)
    for (int n = 1; n <= 6; ++n) {
      FindImage(d, n);
      if (n > 1) FindHomography(d, n);
    }
  fs::create_directories(out_root, ec);
  Check(fs::is_directory(out_root), out_root + ": cannot create the directory");
  std::vector<HPatchesMakerStats> all;
  nlohmann::json seqs = nlohmann::json::array();
  for (size_t i = 0; i < dirs.size(); ++i) {
    std::vector<cv::Mat> images, homographies;
    for (int n = 1; n <= 6; ++n) {
      images.push_back(LoadGrayImage(FindImage(dirs[i], n)));
      if (n > 1) homographies.push_back(ReadHomography(FindHomography(dirs[i], n)));
    }
    const std::string source = dirs[i].filename().string();
    HPatchesMakerStats st;
    HPatchesSequence seq = MakeHPatchesSequence(HPatchesSequenceName(source), images, homographies, o, &st);
    st.source = source;
    WriteHPatchesSequence((fs::path(out_root) / seq.name).string(), seq);
    all.push_back(st);
    seqs.push_back({{"name", st.name}, {"source", source}, {"patches", st.patches},
                    {"candidates", {{"dog", st.candidates[0]}, {"hessian", st.candidates[1]}, {"harris", st.candidates[2]}}},
                    {"kept", {{"dog", st.kept[0]}, {"hessian", st.kept[1]}, {"harris", st.kept[2]}}},
                    {"median_overlap", {{"e", st.median_overlap[0]}, {"h", st.median_overlap[1]}, {"t", st.median_overlap[2]}}}});
    if (progress) progress(i + 1, dirs.size());
  }
  auto jitter = [](const HPatchesJitter& j) {
    return nlohmann::json{{"rotation_deg", j.rotation_deg}, {"log2_scale", j.log2_scale}, {"translation", j.translation}};
  };
  nlohmann::json manifest = {
      {"source", sequences_dir}, {"sequences", seqs},
      {"options", {{"max_patches", o.max_patches}, {"region_factor", o.region_factor}, {"min_scale", o.min_scale},
                   {"max_per_detector", o.max_per_detector}, {"seed", o.seed}, {"oriented", o.oriented},
                   {"jitter", {{"e", jitter(o.easy)}, {"h", jitter(o.hard)}, {"t", jitter(o.tough)}}}}}};
  WriteFileAtomic((fs::path(out_root) / "hpatches-make.json").string(), manifest.dump(1) + "\n");
  return all;
}

std::optional<bool> HPatchesSetOriented(const std::string& root) {
  const fs::path manifest = fs::path(root) / "hpatches-make.json";
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) return std::nullopt;
  nlohmann::json j = nlohmann::json::parse(ReadFileBytes(manifest.string()), nullptr, false);
  Check(j.is_object(), manifest.string() + ": not a JSON object");
  // Sets made before the option existed are upright.
  return j.value("options", nlohmann::json::object()).value("oriented", false);
}

}  // namespace geodesc
