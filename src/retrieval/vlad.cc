#include "retrieval/vlad.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <set>

#include "util/atomic_file.h"
#include "util/binary_io.h"
#include "util/checksum.h"
#include "util/error.h"

namespace geodesc {

namespace {
const char kCodebookMagic[8] = {'G', 'D', 'V', 'L', 'A', 'D', '\0', '\1'};
constexpr uint32_t kVersion = 1;
constexpr size_t kModelIdBytes = 64;
}  // namespace

void VladTrainingOptions::Check() const {
  geodesc::Check(clusters >= 2 && clusters <= 4096, "VLAD codebook: clusters must be in 2..4096");
  geodesc::Check(iterations >= 1 && attempts >= 1, "VLAD codebook: iterations and attempts must be >= 1");
}

VladCodebook TrainVladCodebook(const cv::Mat& samples, DescriptorKind kind, const std::string& model_id,
                               const VladTrainingOptions& options) {
  options.Check();
  Check(samples.type() == CV_32F && samples.rows >= options.clusters,
        "VLAD codebook: need at least " + std::to_string(options.clusters) + " float descriptors, got " +
            std::to_string(samples.rows));
  cv::theRNG().state = options.seed;  // kmeans++ seeding draws from OpenCV's global RNG
  cv::Mat labels, centers;
  cv::kmeans(samples, options.clusters, labels,
             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.iterations, 1e-4),
             options.attempts, cv::KMEANS_PP_CENTERS, centers);
  return {centers, kind, model_id};
}

void WriteVladCodebook(const std::string& path, const VladCodebook& c) {
  Check(c.centers.type() == CV_32F && c.centers.rows >= 1, path + ": empty codebook");
  Check(c.model_id.size() < kModelIdBytes, path + ": model id too long");
  ByteWriter w;
  w.Append(kCodebookMagic, sizeof(kCodebookMagic));
  w.Put<uint32_t>(kVersion);
  w.Put<uint32_t>(static_cast<uint32_t>(c.kind));
  w.Put<uint32_t>(static_cast<uint32_t>(c.centers.rows));
  w.Put<uint32_t>(static_cast<uint32_t>(c.centers.cols));
  const size_t id_at = w.size();
  w.Append(c.model_id.data(), c.model_id.size());
  w.PadTo(id_at + kModelIdBytes);
  cv::Mat centers = c.centers.isContinuous() ? c.centers : c.centers.clone();
  w.Append(centers.data, centers.total() * sizeof(float));
  w.Put(Fnv1a64(w.bytes().data(), w.size()));
  WriteFileAtomic(path, w.bytes().data(), w.size());
}

VladCodebook ParseVladCodebook(const uint8_t* data, size_t size, const std::string& path) {
  Check(size >= sizeof(kCodebookMagic) + 16 + kModelIdBytes + 8 &&
            std::memcmp(data, kCodebookMagic, sizeof(kCodebookMagic)) == 0,
        path + ": not a geodesc VLAD codebook");
  uint64_t stored;
  std::memcpy(&stored, data + size - 8, 8);
  Check(stored == Fnv1a64(data, size - 8), path + ": checksum mismatch (damaged file)");
  ByteReader r(data, size - 8, path);
  r.Skip(sizeof(kCodebookMagic));
  const uint32_t version = r.Get<uint32_t>();
  Check(version == kVersion, path + ": codebook version " + std::to_string(version) + ", this build reads " +
                                 std::to_string(kVersion));
  VladCodebook c;
  const uint32_t kind = r.Get<uint32_t>(), k = r.Get<uint32_t>(), d = r.Get<uint32_t>();
  Check(k >= 1 && k <= 4096 && d >= 1 && d <= 4096, path + ": implausible codebook size");
  Check(kind <= static_cast<uint32_t>(DescriptorKind::kDspSift), path + ": unknown descriptor kind " + std::to_string(kind));
  c.kind = static_cast<DescriptorKind>(kind);
  const uint8_t* id = r.Skip(kModelIdBytes);
  r.Require(size_t{k} * d * sizeof(float));  // before allocating what the header claims
  c.model_id.assign(reinterpret_cast<const char*>(id), strnlen(reinterpret_cast<const char*>(id), kModelIdBytes));
  c.centers.create(static_cast<int>(k), static_cast<int>(d), CV_32F);
  r.Read(c.centers.data, size_t{k} * d * sizeof(float));
  Check(r.remaining() == 0, path + ": stray bytes after the centres");
  return c;
}

VladCodebook ReadVladCodebook(const std::string& path) {
  std::vector<uint8_t> bytes = ReadFileBytes(path);
  return ParseVladCodebook(bytes.data(), bytes.size(), path);
}

cv::Mat VladVector(const VladCodebook& c, const FeatureSet& features) {
  Check(features.kind == c.kind && features.model_id == c.model_id,
        std::string("VLAD: the codebook was trained on ") + DescriptorKindName(c.kind) +
            (c.model_id.empty() ? "" : " model " + c.model_id) + " descriptors, these are " +
            DescriptorKindName(features.kind) + (features.model_id.empty() ? "" : " model " + features.model_id));
  const int k = c.centers.rows, d = c.centers.cols;
  cv::Mat v = cv::Mat::zeros(k, d, CV_32F);
  if (features.size() == 0) return v.reshape(1, 1);
  cv::Mat x = FloatDescriptors(features);
  Check(x.cols == d, "VLAD: descriptors of dimension " + std::to_string(x.cols) + ", codebook " + std::to_string(d));
  // Nearest centre by the largest x.c - |c|^2 / 2 (one matrix product).
  cv::Mat scores = x * c.centers.t();
  std::vector<float> half_norm(k);
  for (int j = 0; j < k; ++j) half_norm[j] = 0.5f * static_cast<float>(c.centers.row(j).dot(c.centers.row(j)));
  for (int i = 0; i < x.rows; ++i) {
    const float* s = scores.ptr<float>(i);
    int best = 0;
    for (int j = 1; j < k; ++j)
      if (s[j] - half_norm[j] > s[best] - half_norm[best]) best = j;
    v.row(best) += x.row(i) - c.centers.row(best);
  }
  for (int j = 0; j < k; ++j) {  // power, then intra normalisation
    float* r = v.ptr<float>(j);
    for (int t = 0; t < d; ++t) r[t] = std::copysign(std::sqrt(std::abs(r[t])), r[t]);
    const double n = cv::norm(v.row(j));
    if (n > 0) v.row(j) /= n;
  }
  const double n = cv::norm(v);
  if (n > 0) v /= n;
  return v.reshape(1, 1);
}

std::vector<std::pair<int, int>> RetrievalPairs(const cv::Mat& vectors, int k) {
  Check(k >= 1, "retrieval: k must be >= 1");
  Check(vectors.type() == CV_32F, "retrieval: float vectors expected");
  const int n = vectors.rows;
  constexpr int kBlock = 1024;  // rows of the similarity matrix at a time: N x N would not fit for large N
  std::set<std::pair<int, int>> pairs;
  std::vector<int> order(n);
  for (int b = 0; b < n; b += kBlock) {
    const cv::Mat similarity = vectors.rowRange(b, std::min(n, b + kBlock)) * vectors.t();
    for (int i = b; i < std::min(n, b + kBlock); ++i) {
      std::iota(order.begin(), order.end(), 0);
      const float* s = similarity.ptr<float>(i - b);
      // Ties by index, so the pairs do not depend on the sort's whims.
      auto better = [&](int x, int y) { return s[x] > s[y] || (s[x] == s[y] && x < y); };
      const int take = std::min(k + 1, n);
      std::partial_sort(order.begin(), order.begin() + take, order.end(), better);
      int added = 0;
      for (int t = 0; t < take && added < k; ++t) {
        if (order[t] == i) continue;
        pairs.insert(std::minmax(i, order[t]));
        ++added;
      }
    }
  }
  return {pairs.begin(), pairs.end()};
}

}  // namespace geodesc
