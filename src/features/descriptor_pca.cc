#include "features/descriptor_pca.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "util/atomic_file.h"
#include "util/binary_io.h"
#include "util/checksum.h"
#include "util/error.h"

namespace geodesc {
namespace {

constexpr char kPcaMagic[8] = {'G', 'D', 'P', 'C', 'A', '\x1a', 0, 0};
constexpr uint32_t kPcaFileVersion = 1;

}  // namespace

cv::Mat DescriptorPca::Project(const cv::Mat& descriptors, int dims) const {
  Check(dims >= 1 && dims <= input_dim, "PCA: dims must be in [1, " + std::to_string(input_dim) + "]");
  Check(descriptors.type() == CV_32F && (descriptors.empty() || descriptors.cols == input_dim),
        "PCA: descriptors must be N x " + std::to_string(input_dim) + " float32");
  if (descriptors.empty()) return cv::Mat(0, dims, CV_32F);
  cv::Mat centred;
  cv::subtract(descriptors, cv::repeat(mean, descriptors.rows, 1), centred);
  cv::Mat out = centred * components.rowRange(0, dims).t();
  if (whiten) {
    for (int k = 0; k < dims; ++k) {
      // Directions without variance would blow up; they keep a floor of the largest's 1e-6.
      const double v = std::max(eigenvalues[static_cast<size_t>(k)], 1e-6 * eigenvalues[0]);
      out.col(k) *= 1.0 / std::sqrt(v);
    }
  }
  for (int i = 0; i < out.rows; ++i) {
    cv::Mat row = out.row(i);
    const double n = cv::norm(row);
    if (n > 0) row /= n;
  }
  return out;
}

DescriptorPca FitDescriptorPca(const cv::Mat& descriptors, bool whiten) {
  Check(descriptors.type() == CV_32F && descriptors.cols >= 2, "PCA: descriptors must be float32 rows");
  Check(descriptors.rows > descriptors.cols, "PCA: needs more descriptors (" + std::to_string(descriptors.rows) +
                                                 ") than dimensions (" + std::to_string(descriptors.cols) + ")");
  DescriptorPca pca;
  pca.input_dim = descriptors.cols;
  pca.whiten = whiten;
  pca.samples = static_cast<size_t>(descriptors.rows);
  cv::Mat covariance, mean;
  cv::calcCovarMatrix(descriptors, covariance, mean, cv::COVAR_NORMAL | cv::COVAR_ROWS | cv::COVAR_SCALE, CV_64F);
  cv::Mat values, vectors;
  cv::eigen(covariance, values, vectors);  // descending, rows are eigenvectors
  mean.convertTo(pca.mean, CV_32F);
  vectors.convertTo(pca.components, CV_32F);
  for (int k = 0; k < values.rows; ++k) pca.eigenvalues.push_back(std::max(0.0, values.at<double>(k)));
  return pca;
}

void WriteDescriptorPca(const std::string& path, const DescriptorPca& pca) {
  const int d = pca.input_dim;
  Check(pca.mean.type() == CV_32F && pca.mean.total() == static_cast<size_t>(d) && pca.components.type() == CV_32F &&
            pca.components.rows == d && pca.components.cols == d && pca.eigenvalues.size() == static_cast<size_t>(d),
        path + ": PCA arrays do not match its dimension");
  nlohmann::json header = {{"model_id", pca.model_id}, {"input_dim", d},         {"whiten", pca.whiten},
                           {"samples", pca.samples},   {"images", pca.images},   {"source", pca.source},
                           {"eigenvalues", pca.eigenvalues}};
  const std::string json = header.dump();
  ByteWriter w;
  w.Append(kPcaMagic, 8);
  w.Put<uint32_t>(kPcaFileVersion);
  w.Put<uint32_t>(static_cast<uint32_t>(json.size()));
  w.Append(json.data(), json.size());
  cv::Mat mean = pca.mean.isContinuous() ? pca.mean : pca.mean.clone();
  cv::Mat comp = pca.components.isContinuous() ? pca.components : pca.components.clone();
  w.Append(mean.ptr<float>(), sizeof(float) * d);
  w.Append(comp.ptr<float>(), sizeof(float) * d * d);
  w.Put(Fnv1a64(w.bytes().data(), w.size()));
  WriteFileAtomic(path, w.bytes().data(), w.size());
}

DescriptorPca ReadDescriptorPca(const std::string& path) {
  const std::vector<uint8_t> bytes = ReadFileBytes(path);
  Check(bytes.size() >= 24 && std::memcmp(bytes.data(), kPcaMagic, 8) == 0, path + ": not a geodesc PCA file");
  uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  Check(stored == Fnv1a64(bytes.data(), bytes.size() - 8), path + ": checksum mismatch (truncated or damaged PCA file)");
  ByteReader r(bytes.data(), bytes.size() - 8, path);
  r.Skip(8);
  const uint32_t version = r.Get<uint32_t>();
  Check(version == kPcaFileVersion, path + ": PCA file version " + std::to_string(version) + ", this build reads " +
                                 std::to_string(kPcaFileVersion));
  const uint32_t json_bytes = r.Get<uint32_t>();
  r.Require(json_bytes);
  const char* text = reinterpret_cast<const char*>(r.Skip(json_bytes));
  DescriptorPca pca;
  try {
    const nlohmann::json h = nlohmann::json::parse(text, text + json_bytes);
    pca.model_id = h.at("model_id").get<std::string>();
    pca.input_dim = h.at("input_dim").get<int>();
    pca.whiten = h.at("whiten").get<bool>();
    pca.samples = h.value("samples", size_t{0});
    pca.images = h.value("images", size_t{0});
    pca.source = h.value("source", std::string());
    pca.eigenvalues = h.at("eigenvalues").get<std::vector<double>>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": malformed PCA header (" + e.what() + ")");
  }
  const int d = pca.input_dim;
  Check(d >= 2 && d <= 4096 && pca.eigenvalues.size() == static_cast<size_t>(d), path + ": bad PCA dimension");
  Check(r.remaining() == sizeof(float) * (static_cast<size_t>(d) + static_cast<size_t>(d) * d),
        path + ": PCA data size does not match its dimension");
  pca.mean.create(1, d, CV_32F);
  pca.components.create(d, d, CV_32F);
  r.Read(pca.mean.ptr<float>(), sizeof(float) * d);
  r.Read(pca.components.ptr<float>(), sizeof(float) * d * d);
  for (const float* p = pca.components.ptr<float>(); p != pca.components.ptr<float>() + d * d; ++p)
    Check(std::isfinite(*p), path + ": PCA components hold NaN or infinite values");
  return pca;
}

std::string DefaultPcaPath(const std::string& model_path) {
  return std::filesystem::path(model_path).replace_extension(".pca").string();
}

}  // namespace geodesc
