#include "describe/view_synthesis.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "util/error.h"
#include "util/timer.h"

namespace geodesc {

void ViewSynthesisOptions::Check() const {
  geodesc::Check(!tilts.empty() && tilts.size() <= 8, "view synthesis: give 1 to 8 tilts");
  for (double t : tilts) geodesc::Check(std::isfinite(t) && t > 1 && t <= 8, "view synthesis: tilts must be in (1, 8]");
  geodesc::Check(std::isfinite(rotation_step_deg) && rotation_step_deg >= 5 && rotation_step_deg <= 180,
                 "view synthesis: the rotation step must be in [5, 180] degrees");
  geodesc::Check(max_keypoints_per_view >= 16, "view synthesis: at least 16 keypoints per view");
  geodesc::Check(min_inliers >= 0, "view synthesis: min_inliers must be >= 0");
  geodesc::Check(duplicate_px >= 0 && duplicate_px <= 20, "view synthesis: duplicate_px must be in [0, 20]");
  geodesc::Check(std::isfinite(duplicate_scale) && duplicate_scale >= 1,
                 "view synthesis: duplicate_scale must be >= 1");
}

std::vector<SyntheticView> PlanViews(const ViewSynthesisOptions& options) {
  options.Check();
  std::vector<SyntheticView> views;
  for (double t : options.tilts) {
    const double step = options.rotation_step_deg / t;
    for (double r = 0; r < 180.0 - 1e-9; r += step) {
      SyntheticView v;
      v.tilt = t;
      v.rotation_deg = r;
      views.push_back(v);
    }
  }
  return views;
}

cv::Mat RenderView(const cv::Mat& gray, SyntheticView* view) {
  Check(!gray.empty() && gray.type() == CV_8UC1, "view synthesis needs an 8-bit grayscale image");
  const double a = view->rotation_deg * CV_PI / 180.0, c = std::cos(a), s = std::sin(a);
  // Rotation about the origin, then translated so that the whole image fits.
  const double w = gray.cols, h = gray.rows;
  const double xs[4] = {0, w - 1, w - 1, 0}, ys[4] = {0, 0, h - 1, h - 1};
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int k = 0; k < 4; ++k) {
    const double x = c * xs[k] - s * ys[k], y = s * xs[k] + c * ys[k];
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  const cv::Matx23d rotate(c, -s, -x0, s, c, -y0);
  const int rw = static_cast<int>(std::ceil(x1 - x0)) + 1, rh = static_cast<int>(std::ceil(y1 - y0)) + 1;
  cv::Mat rotated;
  cv::warpAffine(gray, rotated, cv::Mat(rotate), cv::Size(rw, rh), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  // Tilt: blur along x (ASIFT's anti-aliasing, 0.8 sqrt(t^2 - 1)), then compress x by 1/t.
  const double t = view->tilt;
  cv::Mat blurred;
  cv::GaussianBlur(rotated, blurred, cv::Size(0, 0), 0.8 * std::sqrt(t * t - 1), 0.01, cv::BORDER_REFLECT_101);
  const int tw = std::max(1, static_cast<int>(std::lround(rw / t)));
  cv::Mat out;
  cv::resize(blurred, out, cv::Size(tw, rh), 0, 0, cv::INTER_LINEAR);
  // cv::resize maps x_dst = (x_src + 0.5) sx - 0.5 with sx = tw / rw.
  const double sx = static_cast<double>(tw) / rw;
  const cv::Matx33d squeeze(sx, 0, 0.5 * sx - 0.5, 0, 1, 0, 0, 0, 1);
  const cv::Matx33d r3(rotate(0, 0), rotate(0, 1), rotate(0, 2), rotate(1, 0), rotate(1, 1), rotate(1, 2), 0, 0, 1);
  const cv::Matx33d m = squeeze * r3;
  view->to_view = cv::Matx23d(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2));
  return out;
}

Keypoints MapToOriginal(const Keypoints& view_keypoints, const cv::Matx23d& to_view, int width, int height,
                        std::vector<int>* kept) {
  const cv::Matx22d m(to_view(0, 0), to_view(0, 1), to_view(1, 0), to_view(1, 1));
  const cv::Matx22d inv = m.inv();
  const cv::Vec2d b(to_view(0, 2), to_view(1, 2));
  const double stretch = std::sqrt(std::abs(cv::determinant(inv)));
  Keypoints out;
  if (kept) kept->clear();
  for (size_t i = 0; i < view_keypoints.size(); ++i) {
    const Keypoint& k = view_keypoints[i];
    const cv::Vec2d p = inv * (cv::Vec2d(k.x, k.y) - b);
    if (!(p[0] >= 0 && p[1] >= 0 && p[0] <= width - 1 && p[1] <= height - 1)) continue;
    const cv::Vec2d d = inv * cv::Vec2d(std::cos(k.orientation), std::sin(k.orientation));
    Keypoint o = k;
    o.x = static_cast<float>(p[0]);
    o.y = static_cast<float>(p[1]);
    o.scale = static_cast<float>(k.scale * stretch);
    double angle = std::atan2(d[1], d[0]);
    if (angle < 0) angle += 2 * CV_PI;
    o.orientation = static_cast<float>(angle);
    o.octave = 0;  // no longer a level of this image's scale space
    out.push_back(o);
    if (kept) kept->push_back(static_cast<int>(i));
  }
  return out;
}

ViewKeypoints SynthesiseViewKeypoints(const cv::Mat& gray, const Keypoints& plain, const SiftDetectorOptions& detector,
                                      const ViewSynthesisOptions& options) {
  options.Check();
  SiftDetectorOptions per_view = detector;
  per_view.max_keypoints = options.max_keypoints_per_view;
  // Kept keypoints on a grid of duplicate_px cells: a candidate is compared
  // with those of its own and the 8 neighbouring cells.
  const double cell = std::max(options.duplicate_px, 1e-3);
  auto key = [&](double x, double y) {
    return std::make_pair(static_cast<long>(std::floor(x / cell)), static_cast<long>(std::floor(y / cell)));
  };
  std::map<std::pair<long, long>, std::vector<Keypoint>> kept;
  auto add = [&](const Keypoint& k) { kept[key(k.x, k.y)].push_back(k); };
  auto duplicate = [&](const Keypoint& k) {
    const auto [cx, cy] = key(k.x, k.y);
    for (long dy = -1; dy <= 1; ++dy) {
      for (long dx = -1; dx <= 1; ++dx) {
        auto it = kept.find({cx + dx, cy + dy});
        if (it == kept.end()) continue;
        for (const Keypoint& o : it->second) {
          const double ratio = std::max(k.scale, o.scale) / std::max(1e-6f, std::min(k.scale, o.scale));
          if (std::hypot(o.x - k.x, o.y - k.y) <= options.duplicate_px && ratio < options.duplicate_scale) return true;
        }
      }
    }
    return false;
  };
  for (const Keypoint& k : plain) add(k);
  ViewKeypoints out;
  for (SyntheticView v : PlanViews(options)) {
    cv::Mat image = RenderView(gray, &v);
    const Keypoints found = DetectSiftKeypoints(image, per_view);
    std::vector<int> index;
    const Keypoints mapped = MapToOriginal(found, v.to_view, gray.cols, gray.rows, &index);
    // Against the earlier views only: within one view, the detector's copies of
    // a point at other orientations are kept, as in the plain features.
    std::vector<size_t> fresh;
    for (size_t i = 0; i < mapped.size(); ++i)
      if (!duplicate(mapped[i])) fresh.push_back(i);
    if (fresh.empty()) continue;
    const int view = static_cast<int>(out.images.size());
    out.images.push_back(std::move(image));
    for (size_t i : fresh) {
      add(mapped[i]);
      out.original.push_back(mapped[i]);
      out.in_view.push_back(found[static_cast<size_t>(index[i])]);
      out.view_image.push_back(view);
    }
  }
  return out;
}

namespace {

// Features of every view of one image: [0] the plain features, then the synthetic views.
std::vector<FeatureSet> ViewFeatures(const cv::Mat& gray, const FeatureSet& plain, FeatureExtractor* extractor,
                                     const std::vector<SyntheticView>& plan) {
  std::vector<FeatureSet> out{plain};
  for (SyntheticView v : plan) {
    const cv::Mat image = RenderView(gray, &v);
    FeatureSet f = extractor->Extract(image);
    std::vector<int> kept;
    f.keypoints = MapToOriginal(f.keypoints, v.to_view, gray.cols, gray.rows, &kept);
    cv::Mat d(static_cast<int>(kept.size()), f.descriptors.cols, f.descriptors.type());
    for (size_t k = 0; k < kept.size(); ++k) f.descriptors.row(kept[k]).copyTo(d.row(static_cast<int>(k)));
    f.descriptors = d;
    f.image_width = gray.cols;
    f.image_height = gray.rows;
    out.push_back(std::move(f));
  }
  return out;
}

// The views' features as one set; offsets[v] = index of view v's first keypoint.
FeatureSet Unite(const std::vector<FeatureSet>& views, std::vector<size_t>* offsets) {
  FeatureSet u = views[0];
  u.keypoints.clear();
  std::vector<cv::Mat> rows;
  offsets->clear();
  for (const FeatureSet& f : views) {
    offsets->push_back(u.keypoints.size());
    u.keypoints.insert(u.keypoints.end(), f.keypoints.begin(), f.keypoints.end());
    if (!f.descriptors.empty()) rows.push_back(f.descriptors);
  }
  if (!rows.empty()) cv::vconcat(rows, u.descriptors);
  return u;
}

}  // namespace

ViewSynthesisResult MatchWithViewSynthesis(const cv::Mat& gray_a, const cv::Mat& gray_b,
                                           const ExtractionOptions& extraction, const PairMatchOptions& matching,
                                           const ViewSynthesisOptions& options) {
  options.Check();
  ViewSynthesisResult r;
  Timer timer;
  ExtractionOptions plain_extraction = extraction;
  plain_extraction.view_synthesis = false;  // the views are matched pair by pair here, not united at extraction
  FeatureExtractor extractor(plain_extraction);
  const FeatureSet plain_a = extractor.Extract(gray_a), plain_b = extractor.Extract(gray_b);
  const PairMatchResult plain = MatchFeatureSets(plain_a, plain_b, matching);
  r.plain_inliers = plain.num_inliers();
  r.seconds_plain = timer.Seconds();
  if (static_cast<int>(plain.num_inliers()) >= options.min_inliers && options.min_inliers > 0) {
    r.a = plain_a;
    r.b = plain_b;
    r.putative = plain.putative;
    r.verification = plain.verification;
    return r;
  }
  timer.Restart();
  r.synthesised = true;
  ExtractionOptions per_view = plain_extraction;
  per_view.detector.max_keypoints = options.max_keypoints_per_view;
  FeatureExtractor view_extractor(per_view);
  const std::vector<SyntheticView> plan = PlanViews(options);
  const std::vector<FeatureSet> va = ViewFeatures(gray_a, plain_a, &view_extractor, plan);
  const std::vector<FeatureSet> vb = ViewFeatures(gray_b, plain_b, &view_extractor, plan);
  r.views_a = va.size();
  r.views_b = vb.size();
  std::vector<size_t> off_a, off_b;
  r.a = Unite(va, &off_a);
  r.b = Unite(vb, &off_b);
  // Every pair of views; then one match per physical correspondence (the smallest distance).
  std::vector<Match> all;
  for (size_t i = 0; i < va.size(); ++i) {
    for (size_t j = 0; j < vb.size(); ++j) {
      if (va[i].size() < 2 || vb[j].size() < 2) continue;
      const std::vector<Match> m =
          (i == 0 && j == 0) ? plain.putative
                             : MatchDescriptors(FloatDescriptors(va[i]), FloatDescriptors(vb[j]), matching.matching);
      for (Match x : m) {
        x.a = static_cast<decltype(x.a)>(x.a + off_a[i]);
        x.b = static_cast<decltype(x.b)>(x.b + off_b[j]);
        all.push_back(x);
      }
    }
  }
  std::sort(all.begin(), all.end(), [](const Match& x, const Match& y) { return x.distance < y.distance; });
  const double cell = std::max(options.duplicate_px, 1e-3);
  std::map<std::pair<long, long>, std::vector<size_t>> grid;  // cell of the a end -> kept matches
  auto key = [&](const Keypoint& k, int dx, int dy) {
    return std::make_pair(static_cast<long>(std::floor(k.x / cell)) + dx, static_cast<long>(std::floor(k.y / cell)) + dy);
  };
  for (const Match& x : all) {
    const Keypoint& ka = r.a.keypoints[x.a];
    const Keypoint& kb = r.b.keypoints[x.b];
    bool duplicate = false;
    for (int dy = -1; dy <= 1 && !duplicate; ++dy) {
      for (int dx = -1; dx <= 1 && !duplicate; ++dx) {
        auto it = grid.find(key(ka, dx, dy));
        if (it == grid.end()) continue;
        for (size_t k : it->second) {
          const Keypoint& pa = r.a.keypoints[r.putative[k].a];
          const Keypoint& pb = r.b.keypoints[r.putative[k].b];
          if (std::hypot(pa.x - ka.x, pa.y - ka.y) <= options.duplicate_px &&
              std::hypot(pb.x - kb.x, pb.y - kb.y) <= options.duplicate_px) {
            duplicate = true;
            break;
          }
        }
      }
    }
    if (duplicate) continue;
    grid[key(ka, 0, 0)].push_back(r.putative.size());
    r.putative.push_back(x);
  }
  r.verification.inlier.assign(r.putative.size(), false);
  if (matching.verify) r.verification = VerifyMatches(r.a.keypoints, r.b.keypoints, r.putative, matching.verification);
  r.seconds_views = timer.Seconds();
  return r;
}

}  // namespace geodesc
