#include "evaluation/hpatches_tasks.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "evaluation/metrics.h"
#include "util/error.h"
#include "util/statistics.h"

namespace geodesc {
namespace {

constexpr char kLevels[] = {'e', 'h', 't'};

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMap = Eigen::Map<const RowMatrix>;

ConstMap AsEigen(const cv::Mat& m) {
  Check(m.type() == CV_32F && m.isContinuous(), "HPatches descriptors must be continuous float32 matrices");
  return ConstMap(m.ptr<float>(), m.rows, m.cols);
}

// Squared L2 distances between rows of a[begin, end) and all rows of b.
RowMatrix SquaredDistances(const cv::Mat& a, int begin, int end, const cv::Mat& b) {
  ConstMap A = AsEigen(a), B = AsEigen(b);
  auto Ab = A.middleRows(begin, end - begin);
  RowMatrix d = -2.0f * (Ab * B.transpose());
  Eigen::VectorXf an = Ab.rowwise().squaredNorm(), bn = B.rowwise().squaredNorm();
  d.colwise() += an;
  d.rowwise() += bn.transpose();
  return d.cwiseMax(0.0f);
}

float L2(const cv::Mat& a, int ra, const cv::Mat& b, int rb) {
  const float* x = a.ptr<float>(ra);
  const float* y = b.ptr<float>(rb);
  double s = 0;
  for (int c = 0; c < a.cols; ++c) {
    double d = static_cast<double>(x[c]) - y[c];
    s += d * d;
  }
  return static_cast<float>(std::sqrt(s));
}

void CheckSequences(const std::vector<HPatchesDescribed>& seqs) {
  Check(seqs.size() >= 2, "HPatches evaluation needs at least two sequences (inter-sequence negatives, distractors)");
  int dim = -1;
  for (const HPatchesDescribed& s : seqs) {
    Check(s.descriptors.size() == static_cast<size_t>(kHPatchesImageCount), s.name + ": needs 16 descriptor matrices");
    const int n = s.descriptors[0].rows;
    Check(n >= 2, s.name + ": needs at least two patches");
    for (const cv::Mat& d : s.descriptors) {
      Check(d.rows == n, s.name + ": descriptor matrices of different lengths");
      if (dim < 0) dim = d.cols;
      Check(d.cols == dim, s.name + ": descriptors of different dimensions");
      AsEigen(d);
    }
    Check(s.ref_patch_std.size() == static_cast<size_t>(n), s.name + ": one ref patch std per patch needed");
  }
}

}  // namespace

void HPatchesTaskOptions::Check() const {
  geodesc::Check(verification_pairs >= 5, "HPatches: need at least 5 verification pairs");
  geodesc::Check(imbalance > 0 && imbalance <= 1, "HPatches: imbalance must be in (0, 1]");
  geodesc::Check(retrieval_queries >= 1 && retrieval_distractors >= 1, "HPatches: need queries and distractors");
  geodesc::Check(!pool_sizes.empty(), "HPatches: need at least one pool size");
  for (size_t k : pool_sizes) geodesc::Check(k > 5, "HPatches: a pool holds 5 positives, sizes must exceed 5");
  geodesc::Check(std::is_sorted(pool_sizes.begin(), pool_sizes.end()), "HPatches: pool sizes must be ascending");
}

std::vector<float> RefPatchStd(const HPatchesSequence& seq) {
  std::vector<float> out(seq.size());
  for (size_t k = 0; k < seq.size(); ++k) {
    cv::Scalar mean, stddev;
    cv::meanStdDev(seq.Patch(0, k), mean, stddev);
    out[k] = static_cast<float>(stddev[0]);
  }
  return out;
}

nlohmann::json EvaluateVerification(const std::vector<HPatchesDescribed>& seqs, const HPatchesTaskOptions& o) {
  CheckSequences(seqs);
  o.Check();
  // The pairs of gen_verif(): a sequence (uniform), two distinct patches and two
  // distinct image ids in 0..4 (0 = ref, i = <level>i; as the official files,
  // <level>5 is never drawn). Positive: patch 1 in both images; intra negative:
  // patch 1 vs patch 2; inter negative: patch 1 vs a random patch of another
  // sequence (the official draw may hit the same sequence; we exclude it).
  std::mt19937_64 rng(o.seed);
  const size_t n = o.verification_pairs;
  struct Pair { uint32_t s, s2, i1, i2, i3; uint8_t t1, t2; };
  std::vector<Pair> pairs(n);
  std::uniform_int_distribution<uint32_t> pick_seq(0, static_cast<uint32_t>(seqs.size() - 1));
  for (Pair& p : pairs) {
    p.s = pick_seq(rng);
    uint32_t len = static_cast<uint32_t>(seqs[p.s].ref_patch_std.size());
    std::uniform_int_distribution<uint32_t> pick_idx(0, len - 1), pick_other(0, len - 2);
    p.i1 = pick_idx(rng);
    p.i2 = pick_other(rng);
    if (p.i2 >= p.i1) ++p.i2;
    std::uniform_int_distribution<int> pick_t(0, 4), pick_t2(0, 3);
    p.t1 = static_cast<uint8_t>(pick_t(rng));
    int t2 = pick_t2(rng);
    p.t2 = static_cast<uint8_t>(t2 >= p.t1 ? t2 + 1 : t2);
  }
  std::uniform_int_distribution<uint32_t> pick_other_seq(0, static_cast<uint32_t>(seqs.size() - 2));
  for (Pair& p : pairs) {
    p.s2 = pick_other_seq(rng);
    if (p.s2 >= p.s) ++p.s2;
    std::uniform_int_distribution<uint32_t> pick_idx(0, static_cast<uint32_t>(seqs[p.s2].ref_patch_std.size() - 1));
    p.i3 = pick_idx(rng);
  }
  const size_t n_imbalanced_pos = static_cast<size_t>(static_cast<double>(n) * o.imbalance);
  nlohmann::json out;
  std::vector<double> aps, aucs;
  for (char level : kLevels) {
    std::vector<float> pos(n), intra(n), inter(n);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < static_cast<long>(n); ++i) {
      const Pair& p = pairs[static_cast<size_t>(i)];
      const cv::Mat& a = seqs[p.s].descriptors[static_cast<size_t>(HPatchesImageIndex(level, p.t1))];
      const cv::Mat& b = seqs[p.s].descriptors[static_cast<size_t>(HPatchesImageIndex(level, p.t2))];
      const cv::Mat& c = seqs[p.s2].descriptors[static_cast<size_t>(HPatchesImageIndex(level, p.t2))];
      pos[static_cast<size_t>(i)] = L2(a, static_cast<int>(p.i1), b, static_cast<int>(p.i1));
      intra[static_cast<size_t>(i)] = L2(a, static_cast<int>(p.i1), b, static_cast<int>(p.i2));
      inter[static_cast<size_t>(i)] = L2(a, static_cast<int>(p.i1), c, static_cast<int>(p.i3));
    }
    nlohmann::json level_json;
    for (const char* kind : {"inter", "intra"}) {
      const std::vector<float>& neg = std::string(kind) == "inter" ? inter : intra;
      // [negatives; positives], scored by -distance, as eval_verification().
      std::vector<float> scores;
      std::vector<int> labels;
      scores.reserve(2 * n);
      labels.reserve(2 * n);
      for (float d : neg) { scores.push_back(-d); labels.push_back(0); }
      for (float d : pos) { scores.push_back(-d); labels.push_back(1); }
      double auc = RocAuc(scores, labels);
      scores.resize(n + n_imbalanced_pos);
      labels.resize(n + n_imbalanced_pos);
      double ap = TrapezoidalAveragePrecision(scores, labels);
      level_json[kind] = {{"ap", ap}, {"auc", auc}};
      aps.push_back(ap);
      aucs.push_back(auc);
    }
    out[std::string(1, level)] = level_json;
  }
  out["mean_ap"] = Mean(aps);
  out["mean_auc"] = Mean(aucs);
  out["positives"] = n;
  out["negatives"] = n;
  out["imbalanced_positives"] = n_imbalanced_pos;
  return out;
}

nlohmann::json EvaluateMatching(const std::vector<HPatchesDescribed>& seqs) {
  CheckSequences(seqs);
  nlohmann::json per_seq;
  // [level][0: view, 1: illum] -> per-sequence mean APs
  std::vector<double> groups[3][2], success[3][2];
  for (const HPatchesDescribed& s : seqs) {
    const cv::Mat& ref = s.descriptors[0];
    const int n = ref.rows;
    nlohmann::json sj;
    for (int l = 0; l < 3; ++l) {
      std::vector<double> aps, srs;
      for (int target = 1; target <= 5; ++target) {
        const cv::Mat& tgt = s.descriptors[static_cast<size_t>(HPatchesImageIndex(kLevels[l], target))];
        std::vector<float> scores(static_cast<size_t>(n));
        std::vector<int> labels(static_cast<size_t>(n));
        constexpr int kBlock = 1024;
        for (int b = 0; b < n; b += kBlock) {
          int e = std::min(n, b + kBlock);
          RowMatrix d = SquaredDistances(ref, b, e, tgt);
          for (int r = 0; r < e - b; ++r) {
            int best = 0;  // first minimum, as np.argmin
            for (int c = 1; c < n; ++c)
              if (d(r, c) < d(r, best)) best = c;
            scores[static_cast<size_t>(b) + static_cast<size_t>(r)] = -std::sqrt(d(r, best));
            labels[static_cast<size_t>(b) + static_cast<size_t>(r)] = best == b + r;
          }
        }
        size_t correct = 0;
        for (int l2 : labels) correct += l2;
        aps.push_back(TrapezoidalAveragePrecision(scores, labels, static_cast<size_t>(n)));
        srs.push_back(static_cast<double>(correct) / n);
      }
      sj[std::string(1, kLevels[l])] = aps;
      groups[l][s.illumination()].push_back(Mean(aps));
      success[l][s.illumination()].push_back(Mean(srs));
    }
    per_seq[s.name] = sj;
  }
  nlohmann::json out;
  out["sequences"] = per_seq;
  // results.py: per level, mean over the view / illum sequences; avg_v, avg_i
  // the means over levels; the reported figure their mean. A group without
  // sequences (split view or illum) is null and left out of the mean.
  std::vector<double> by_group[2];
  for (int l = 0; l < 3; ++l) {
    nlohmann::json lj;
    for (int g = 0; g < 2; ++g) {
      const char* key = g ? "illum" : "view";
      if (groups[l][g].empty()) {
        lj[key] = nullptr;
        continue;
      }
      lj[key] = Mean(groups[l][g]);
      lj[std::string(key) + "_success_rate"] = Mean(success[l][g]);
      by_group[g].push_back(Mean(groups[l][g]));
    }
    out[std::string(1, kLevels[l])] = lj;
  }
  std::vector<double> means;
  for (int g = 0; g < 2; ++g) {
    const char* key = g ? "mean_illum" : "mean_view";
    if (by_group[g].empty()) {
      out[key] = nullptr;
    } else {
      out[key] = Mean(by_group[g]);
      means.push_back(Mean(by_group[g]));
    }
  }
  out["mean"] = Mean(means);
  return out;
}

nlohmann::json EvaluateRetrieval(const std::vector<HPatchesDescribed>& seqs, const HPatchesTaskOptions& o) {
  CheckSequences(seqs);
  o.Check();
  // gen_retrieval(): 4x the queries and 10x the distractors drawn (sequence
  // uniform, patch uniform), only ref patches with pixel std > 10, duplicates
  // dropped, the first N kept; distractors exclude the queries.
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<uint32_t> pick_seq(0, static_cast<uint32_t>(seqs.size() - 1));
  using Id = std::pair<uint32_t, uint32_t>;
  auto draw = [&](size_t count, size_t keep, const std::set<Id>& exclude) {
    std::vector<Id> ids;
    std::set<Id> seen;
    for (size_t i = 0; i < count && ids.size() < keep; ++i) {
      uint32_t s = pick_seq(rng);
      std::uniform_int_distribution<uint32_t> pick_idx(0, static_cast<uint32_t>(seqs[s].ref_patch_std.size() - 1));
      Id id{s, pick_idx(rng)};
      if (seqs[s].ref_patch_std[id.second] <= o.min_patch_std || exclude.count(id) || !seen.insert(id).second) continue;
      ids.push_back(id);
    }
    return ids;
  };
  std::vector<Id> queries = draw(4 * o.retrieval_queries, o.retrieval_queries, {});
  std::vector<Id> distractors =
      draw(10 * o.retrieval_distractors, o.retrieval_distractors, std::set<Id>(queries.begin(), queries.end()));
  Check(!queries.empty() && !distractors.empty(),
        "HPatches retrieval: no ref patch has a pixel std above " + std::to_string(o.min_patch_std));
  const int dim = seqs[0].descriptors[0].cols;
  auto gather = [&](const std::vector<Id>& ids) {
    cv::Mat m(static_cast<int>(ids.size()), dim, CV_32F);
    for (size_t i = 0; i < ids.size(); ++i)
      seqs[ids[i].first].descriptors[0].row(static_cast<int>(ids[i].second)).copyTo(m.row(static_cast<int>(i)));
    return m;
  };
  cv::Mat q = gather(queries), d = gather(distractors);
  const size_t np = o.pool_sizes.size();
  // sums[level][pool] of AP over queries
  std::vector<std::vector<double>> sums(3, std::vector<double>(np, 0.0));
  size_t min_available = distractors.size(), max_available = 0;
  constexpr int kBlock = 256;
  for (int b = 0; b < q.rows; b += kBlock) {
    int e = std::min(q.rows, b + kBlock);
    RowMatrix dist = SquaredDistances(q, b, e, d);
#pragma omp parallel for schedule(dynamic)
    for (int r = 0; r < e - b; ++r) {
      const Id& query = queries[static_cast<size_t>(b) + static_cast<size_t>(r)];
      // Distractors of other sequences, in drawing order.
      std::vector<float> pool;
      pool.reserve(distractors.size());
      for (size_t j = 0; j < distractors.size(); ++j)
        if (distractors[j].first != query.first) pool.push_back(dist(r, static_cast<int>(j)));
      std::vector<std::vector<double>> local(3, std::vector<double>(np, 0.0));
      for (int l = 0; l < 3; ++l) {
        // The 5 positives come first in the pool: a distractor at equal
        // distance ranks after them (stable sort), so count strictly smaller.
        std::vector<float> positives;
        for (int t = 1; t <= 5; ++t) {
          const cv::Mat& tgt = seqs[query.first].descriptors[static_cast<size_t>(HPatchesImageIndex(kLevels[l], t))];
          float s2 = L2(q, b + r, tgt, static_cast<int>(query.second));
          positives.push_back(s2 * s2);
        }
        std::sort(positives.begin(), positives.end());
        std::vector<size_t> ahead(5, 0);  // distractors ranked before positive j
        size_t used = 0;
        for (size_t k = 0; k < np; ++k) {
          size_t limit = std::min(pool.size(), o.pool_sizes[k] - 5);
          for (; used < limit; ++used) {
            size_t j0 = static_cast<size_t>(std::upper_bound(positives.begin(), positives.end(), pool[used]) -
                                            positives.begin());
            for (size_t j = j0; j < 5; ++j) ++ahead[j];
          }
          std::vector<size_t> ranks(5);
          for (size_t j = 0; j < 5; ++j) ranks[j] = j + ahead[j];
          local[static_cast<size_t>(l)][k] = TrapezoidalAveragePrecisionFromRanks(ranks, 5);
        }
      }
#pragma omp critical
      {
        for (int l = 0; l < 3; ++l)
          for (size_t k = 0; k < np; ++k) sums[static_cast<size_t>(l)][k] += local[static_cast<size_t>(l)][k];
        min_available = std::min(min_available, pool.size());
        max_available = std::max(max_available, pool.size());
      }
    }
  }
  nlohmann::json out;
  std::vector<double> level_means;
  for (int l = 0; l < 3; ++l) {
    nlohmann::json lj;
    std::vector<double> per_pool;
    for (size_t k = 0; k < np; ++k) {
      double m = sums[static_cast<size_t>(l)][k] / static_cast<double>(queries.size());
      lj[std::to_string(o.pool_sizes[k])] = m;
      per_pool.push_back(m);
    }
    lj["mean"] = Mean(per_pool);
    level_means.push_back(Mean(per_pool));
    out[std::string(1, kLevels[l])] = lj;
  }
  out["mean"] = Mean(level_means);
  out["queries"] = queries.size();
  out["distractors"] = distractors.size();
  // A pool can hold at most 5 + the distractors of other sequences; larger
  // nominal pool sizes are truncated there (as the official D_[0:k]).
  out["pool_limit_min"] = 5 + min_available;
  out["pool_limit_max"] = 5 + max_available;
  out["pool_sizes"] = o.pool_sizes;
  return out;
}

nlohmann::json EvaluateHPatches(const std::vector<HPatchesDescribed>& seqs, const HPatchesTaskOptions& options,
                                const ProgressCallback& progress) {
  nlohmann::json out;
  if (progress) progress(0, 3);
  out["verification"] = EvaluateVerification(seqs, options);
  if (progress) progress(1, 3);
  out["matching"] = EvaluateMatching(seqs);
  if (progress) progress(2, 3);
  out["retrieval"] = EvaluateRetrieval(seqs, options);
  if (progress) progress(3, 3);
  out["mean"] = {{"verification", out["verification"]["mean_ap"]},
                 {"matching", out["matching"]["mean"]},
                 {"retrieval", out["retrieval"]["mean"]}};
  nlohmann::json names = nlohmann::json::array();
  size_t patches = 0;
  for (const HPatchesDescribed& s : seqs) {
    names.push_back(s.name);
    patches += s.ref_patch_std.size();
  }
  out["sequences"] = names;
  out["patches_per_image"] = patches;
  out["options"] = {{"verification_pairs", options.verification_pairs}, {"imbalance", options.imbalance},
                    {"retrieval_queries", options.retrieval_queries},
                    {"retrieval_distractors", options.retrieval_distractors},
                    {"min_patch_std", options.min_patch_std}, {"seed", options.seed}};
  return out;
}

}  // namespace geodesc
