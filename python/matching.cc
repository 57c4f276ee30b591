// geodesc.match / match_features / draw_matches: the library's mutual-NN +
// ratio matcher, its RANSAC verification and its match picture. The GIL is
// released while they run.
#include <pybind11/stl.h>

#include "bindings.h"
#include "matching/homography_io.h"
#include "matching/match_visualization.h"
#include "matching/pair_matcher.h"
#include "matching/torch/device_neighbours.h"
#include "network/descriptor_network.h"

namespace geodesc::python {

namespace {

// ratio None: the descriptor's default (as the CLI: the GeoDesc model's
// calibrated ratio, 0.89 without one; 0.8 SIFT); False: no ratio test.
MatchOptions MatchingOptions(const py::object& ratio, bool mutual, const std::string& device,
                             DescriptorKind kind, float model_ratio) {
  MatchOptions o;
  o.ratio = RatioFrom(ratio).Resolve(DefaultRatio(kind, model_ratio));
  o.mutual = mutual;
  o.neighbour_search = NeighbourSearchFor(ParseDevice(device));
  o.Check();
  return o;
}

DescriptorKind KindOf(const py::handle& h) {
  return py::isinstance<FeatureSet>(h) ? h.cast<const FeatureSet&>().kind : DescriptorKind::kGeoDesc;
}

// The calibrated ratio of the model behind `h` (Features from an Extractor), 0 for arrays.
float ModelRatioOf(const py::handle& h) {
  return py::isinstance<FeatureSet>(h) ? h.cast<const FeatureSet&>().model_ratio : 0.0f;
}

py::tuple Match(const py::object& a, const py::object& b, const py::object& ratio, bool mutual,
                const std::string& device) {
  // Two Features objects say what made them: refuse another model or description.
  if (py::isinstance<FeatureSet>(a) && py::isinstance<FeatureSet>(b))
    CheckComparable(a.cast<const FeatureSet&>(), b.cast<const FeatureSet&>(), "desc_a", "desc_b");
  py::object keep_a, keep_b;
  const cv::Mat da = FloatDescriptorsFrom(a, &keep_a), db = FloatDescriptorsFrom(b, &keep_b);
  if (!da.empty() && !db.empty() && da.cols != db.cols)
    throw py::value_error("descriptor dimensions differ: " + std::to_string(da.cols) + " and " +
                          std::to_string(db.cols));
  const MatchOptions options = MatchingOptions(ratio, mutual, device, KindOf(a), ModelRatioOf(a));
  std::vector<geodesc::Match> matches;
  {
    py::gil_scoped_release release;
    matches = MatchDescriptors(da, db, options);
  }
  return MatchesToArrays(matches);
}

py::dict MatchFeatures(const FeatureSet& a, const FeatureSet& b, const py::object& ratio, bool mutual,
                       const std::string& geometry, double threshold, const std::string& device) {
  CheckComparable(a, b, "features_a", "features_b");
  PairMatchOptions options;
  options.matching = MatchingOptions(ratio, mutual, device, a.kind, a.model_ratio);
  options.verification.model = ParseGeometryModel(geometry);
  options.verification.threshold_px = threshold;
  options.verification.Check();
  PairMatchResult result;
  {
    py::gil_scoped_release release;
    result = MatchFeatureSets(a, b, options);
  }
  py::tuple arrays = MatchesToArrays(result.putative);
  py::array_t<bool> inliers(static_cast<py::ssize_t>(result.putative.size()));
  for (size_t i = 0; i < result.putative.size(); ++i)
    inliers.mutable_at(i) = i < result.verification.inlier.size() && result.verification.inlier[i];
  py::dict out;
  out["matches"] = arrays[0];
  out["distances"] = arrays[1];
  out["inliers"] = inliers;
  py::object model = py::none();
  if (!result.verification.model.empty()) {
    py::array_t<double> h({3, 3});
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) h.mutable_at(r, c) = result.verification.model.at<double>(r, c);
    model = h;
  }
  out["model"] = model;
  return out;
}

py::array Draw(const py::object& image_a, const py::object& keypoints_a, const py::object& image_b,
               const py::object& keypoints_b, const py::object& matches, const py::object& inliers, int max_lines,
               bool all_matches, const std::string& caption) {
  py::object keep_a, keep_b;
  const cv::Mat ia = DisplayImage(image_a, &keep_a), ib = DisplayImage(image_b, &keep_b);
  const Keypoints ka = KeypointsFrom(keypoints_a), kb = KeypointsFrom(keypoints_b);
  const std::vector<geodesc::Match> m = MatchesFrom(matches, py::none());
  std::vector<bool> flags(m.size(), true);  // no flags given: every match is an inlier
  if (!inliers.is_none()) {
    const auto f = PerMatchArray<bool>(inliers, m.size(), "inliers", "be one bool");
    for (size_t i = 0; i < m.size(); ++i) flags[i] = f.at(i);
  }
  MatchDrawingOptions options;
  options.max_lines = max_lines;
  options.all_matches = all_matches;
  options.caption = caption;
  cv::Mat canvas;
  {
    py::gil_scoped_release release;
    canvas = DrawMatches(ia, ka, ib, kb, m, flags, options);
  }
  py::array_t<uint8_t> out({canvas.rows, canvas.cols, 3});
  std::copy(canvas.data, canvas.data + canvas.total() * 3, out.mutable_data());
  return std::move(out);
}

}  // namespace

RatioTestOptions RatioFrom(const py::handle& ratio) {
  RatioTestOptions r;
  if (ratio.is_none()) return r;
  if (py::isinstance<py::bool_>(ratio)) {
    if (ratio.cast<bool>())
      throw py::value_error("ratio=True: give a threshold in (0, 1), False for no ratio test, or None for the "
                            "descriptor's own");
    r.off = true;
    return r;
  }
  try {
    r.threshold = ratio.cast<float>();
  } catch (const py::cast_error&) {
    throw py::type_error("ratio must be a number in (0, 1), False or None");
  }
  r.Check();
  return r;
}

void RegisterMatching(py::module_& m) {
  m.def("match", &Match, py::arg("desc_a"), py::arg("desc_b"), py::arg("ratio") = py::none(),
        py::arg("mutual") = true, py::arg("device") = "auto", R"doc(
Nearest-neighbour matching of two descriptor sets (the CLI's matcher).

desc_a: N x D, desc_b: M x D, float32 unit rows or uint8 (de-quantised), or
Features objects (two Features of different descriptors, models or
descriptions, e.g. pooled and not, raise ValueError).
ratio: Lowe's ratio test d1 <= ratio * d2, a threshold in (0, 1); None: the
descriptor's default, as `geodesc match`: for GeoDesc Features the model's
calibrated ratio (Model.matching_ratio), 0.89 for a model without one or for
bare arrays; 0.8 for SIFT; False: no ratio test (--no-ratio). Anything else
(0, negative, 1 or more, NaN) raises ValueError.
Descriptors holding NaN or infinity raise ValueError.
mutual: keep (i, j) only if i is also j's nearest neighbour.
Returns (matches, distances): K x 2 int64 indices (into desc_a, desc_b) and K
float32 L2 distances.
)doc");
  m.def("match_features", &MatchFeatures, py::arg("features_a"), py::arg("features_b"),
        py::arg("ratio") = py::none(), py::arg("mutual") = true, py::arg("geometry") = "fundamental",
        py::arg("threshold") = 4.0, py::arg("device") = "auto", R"doc(
Matches two Features as `geodesc match` does: match(), then RANSAC
verification with a "fundamental" matrix or a "homography" (threshold in pixels).
Returns a dict: matches K x 2 int64, distances K float32, inliers K bool, and
model (the 3 x 3 float64 matrix, None where estimation failed).
Raises ValueError for features of different descriptors or models.
)doc");
  m.def("draw_matches", &Draw, py::arg("image_a"), py::arg("keypoints_a"), py::arg("image_b"),
        py::arg("keypoints_b"), py::arg("matches"), py::arg("inliers") = py::none(), py::arg("max_lines") = 150,
        py::arg("all_matches") = false, py::arg("caption") = "", R"doc(
The CLI's match picture (`geodesc match --viz`), as an H x W x 3 uint8 BGR image
(cv2.imwrite writes it).

image_a, image_b: H x W or H x W x 3 uint8 (colour is kept). keypoints_a/_b:
Features, N x 4 float arrays or cv2.KeyPoint lists. matches: K x 2 indices;
inliers: K bools (None: all inliers). By default at most max_lines inlier lines
(0: all), spread over image A, each in its own colour; all_matches=True draws
every inlier and, on a second pair of images below, every outlier. caption
begins the banner; the drawn counts follow it.
)doc");
  m.def("read_homography", [](const std::string& path) {
    const cv::Mat h = WithFileErrors([&] { return ReadHomography(path); });
    py::array_t<double> out({3, 3});
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out.mutable_at(r, c) = h.at<double>(r, c);
    return out;
  }, py::arg("path"), "Reads a 3 x 3 homography file (Oxford's H1to3p format) as float64.");
}

}  // namespace geodesc::python
