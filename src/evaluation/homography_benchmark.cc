#include "evaluation/homography_benchmark.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "matching/homography_io.h"
#include "matching/matcher.h"
#include "util/error.h"

namespace geodesc {
namespace fs = std::filesystem;

std::string OxfordChangeType(const std::string& s) {
  if (s == "bikes" || s == "trees") return "blur";
  if (s == "ubc") return "jpeg";
  if (s == "leuven") return "exposure";
  if (s == "graf" || s == "wall") return "viewpoint";
  if (s == "bark" || s == "boat") return "zoom+rotation";
  return "other";
}

namespace {

HomographyPairResult EvaluatePair(const FeatureSet& a, const FeatureSet& b, const cv::Mat& H,
                                  const HomographyBenchmarkOptions& options) {
  HomographyPairResult r;
  const double t2 = options.threshold_px * options.threshold_px;
  // Projections of img1's keypoints; those inside imgN count as features.
  std::vector<cv::Point2d> proj(a.size());
  std::vector<bool> inside(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    proj[i] = ApplyHomography(H, a.keypoints[i].x, a.keypoints[i].y);
    inside[i] = proj[i].x >= 0 && proj[i].y >= 0 && proj[i].x < b.image_width && proj[i].y < b.image_height;
    r.features += inside[i];
  }
  // True matches: what a one-to-one matching can get right at most, the smaller of
  // the number of img1 keypoints with an imgN keypoint within the threshold and
  // the number of imgN keypoints with an img1 projection within it. (Counting
  // positional mutual nearest neighbours instead undercounts keypoints that SIFT
  // duplicates at one position with other orientations, and recall exceeded 1.)
  if (!a.keypoints.empty() && !b.keypoints.empty()) {
    cv::Mat pa(static_cast<int>(a.size()), 2, CV_32F), pb(static_cast<int>(b.size()), 2, CV_32F);
    for (size_t i = 0; i < a.size(); ++i) { pa.at<float>(i, 0) = proj[i].x; pa.at<float>(i, 1) = proj[i].y; }
    for (size_t j = 0; j < b.size(); ++j) { pb.at<float>(j, 0) = b.keypoints[j].x; pb.at<float>(j, 1) = b.keypoints[j].y; }
    NeighbourTable t = TwoNearestNeighbours(pa, pb, 1024);
    size_t a_covered = 0, b_covered = 0;
    for (size_t i = 0; i < a.size(); ++i) a_covered += inside[i] && t.a_nn1[i] >= 0 && t.a_d1[i] <= t2;
    for (size_t j = 0; j < b.size(); ++j) b_covered += t.b_nn1[j] >= 0 && inside[t.b_nn1[j]] && t.b_d1[j] <= t2;
    r.true_matches = std::min(a_covered, b_covered);
  }
  MatchOptions mo;
  mo.ratio = options.ratio;
  mo.mutual = options.mutual;
  std::vector<Match> matches = MatchDescriptors(FloatDescriptors(a), FloatDescriptors(b), mo);
  r.putative = matches.size();
  for (const Match& m : matches) {
    double dx = proj[m.a].x - b.keypoints[m.b].x, dy = proj[m.a].y - b.keypoints[m.b].y;
    r.correct += dx * dx + dy * dy <= t2;
  }
  r.matching_score = r.features ? static_cast<double>(r.correct) / r.features : 0;
  r.recall = r.true_matches ? static_cast<double>(r.correct) / r.true_matches : 0;
  return r;
}

}  // namespace

std::vector<std::string> ListOxfordSequences(const std::string& root) {
  std::error_code ec;
  Check(fs::is_directory(root, ec), root + ": no such directory (expected Oxford sequences, e.g. ../shared/data/eval/oxford)");
  std::vector<std::string> sequences;
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory() && fs::exists(e.path() / "img1.png")) sequences.push_back(e.path().filename().string());
  std::sort(sequences.begin(), sequences.end());
  Check(!sequences.empty(), root + ": no sequences (folders with img1.png and H1toNp.xml)");
  return sequences;
}

std::vector<HomographyPairResult> RunHomographyBenchmark(
    const std::string& root, const std::function<FeatureSet(const std::string&)>& describe,
    const HomographyBenchmarkOptions& options, const ProgressCallback& progress) {
  const std::vector<std::string> sequences = ListOxfordSequences(root);
  std::vector<HomographyPairResult> results;
  size_t done = 0, total = sequences.size() * 5;
  for (const std::string& seq : sequences) {
    fs::path dir = fs::path(root) / seq;
    FeatureSet a = describe((dir / "img1.png").string());
    for (int n = 2; n <= 6; ++n) {
      fs::path img = dir / ("img" + std::to_string(n) + ".png"), h = dir / ("H1to" + std::to_string(n) + "p.xml");
      Check(fs::exists(img) && fs::exists(h), dir.string() + ": missing img" + std::to_string(n) + " or its homography");
      HomographyPairResult r = EvaluatePair(a, describe(img.string()), ReadHomography(h.string()), options);
      r.sequence = seq;
      r.target = n;
      results.push_back(r);
      if (progress) progress(++done, total);
    }
  }
  return results;
}

nlohmann::json SummarizeHomographyBenchmark(const std::vector<HomographyPairResult>& results) {
  struct Acc { double ms = 0, recall = 0; int n = 0; };
  std::map<std::string, Acc> by_seq, by_type;
  Acc all;
  nlohmann::json pairs = nlohmann::json::array();
  for (const HomographyPairResult& r : results) {
    for (Acc* a : {&by_seq[r.sequence], &by_type[OxfordChangeType(r.sequence)], &all}) {
      a->ms += r.matching_score; a->recall += r.recall; ++a->n;
    }
    pairs.push_back({{"sequence", r.sequence}, {"target", r.target}, {"features", r.features},
                     {"putative", r.putative}, {"correct", r.correct}, {"true_matches", r.true_matches},
                     {"matching_score", r.matching_score}, {"recall", r.recall}});
  }
  auto mean = [](const Acc& a) {
    return nlohmann::json{{"matching_score", a.n ? a.ms / a.n : 0}, {"recall", a.n ? a.recall / a.n : 0}, {"pairs", a.n}};
  };
  nlohmann::json seqs, types;
  for (auto& [k, a] : by_seq) seqs[k] = mean(a);
  for (auto& [k, a] : by_type) types[k] = mean(a);
  return {{"pairs", pairs}, {"sequences", seqs}, {"change_types", types}, {"overall", mean(all)}};
}

}  // namespace geodesc
