#include "features/feature_file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstring>
#include <fstream>

#include "util/atomic_file.h"
#include "util/binary_io.h"
#include "util/checksum.h"
#include "util/error.h"

namespace geodesc {
namespace fs = std::filesystem;

namespace {
const char kFeatureFileMagic[8] = {'G', 'D', 'F', 'E', 'A', 'T', '\0', '\1'};
constexpr size_t kHeaderSize = 128;
constexpr size_t kModelIdSize = 64;
constexpr size_t kKeypointBytes = 36;    // version 2: with the affine shape
constexpr size_t kKeypointBytesV1 = 24;  // version 1: without
constexpr uint32_t kAffineShapeFlagV1 = 1;  // version 1, offset 48, bit 0
constexpr uint32_t kMaxPoolingWindows = 64;

// The shape is symmetric positive definite (keypoint.h): anything else would
// cut patches on no ellipse, and has no COLMAP frame (colmap/database.h).
bool HasValidShape(const Keypoint& kp) {
  return std::isfinite(kp.shape_xx) && std::isfinite(kp.shape_xy) && std::isfinite(kp.shape_yy) &&
         kp.shape_xx > 0 && double{kp.shape_xx} * kp.shape_yy - double{kp.shape_xy} * kp.shape_xy > 0;
}
}  // namespace

void WriteFeatureFile(const std::string& path, const FeatureSet& f) {
  const cv::Mat& d = f.descriptors;
  const size_t n = f.keypoints.size();
  Check(d.empty() ? n == 0 : static_cast<size_t>(d.rows) == n,
        path + ": descriptor count does not match keypoint count");
  Check(d.empty() || d.type() == CV_32F || d.type() == CV_8U, path + ": descriptors must be float32 or uint8");
  Check(f.model_id.size() < kModelIdSize, path + ": model id too long");
  CheckFiniteDescriptors(d, path);
  Check(f.description.pooling_windows >= 1 && f.description.pooling_windows <= static_cast<int>(kMaxPoolingWindows),
        path + ": pooling windows must be in [1, 64]");
  for (size_t i = 0; i < n; ++i)
    Check(HasValidShape(f.keypoints[i]),
          path + ": keypoint " + std::to_string(i) + " has an affine shape that is not positive definite");
  const uint32_t dim = d.empty() ? 128u : static_cast<uint32_t>(d.cols);
  ByteWriter w;
  w.Append(kFeatureFileMagic, sizeof(kFeatureFileMagic));
  w.Put<uint32_t>(kFeatureFileVersion);
  w.Put<uint32_t>(static_cast<uint32_t>(n));
  w.Put<uint32_t>(dim);
  w.Put<uint32_t>(d.type() == CV_8U ? 1u : 0u);
  w.Put<uint32_t>(static_cast<uint32_t>(f.kind));
  w.Put<uint32_t>(static_cast<uint32_t>(f.image_width));
  w.Put<uint32_t>(static_cast<uint32_t>(f.image_height));
  w.Put<float>(f.model_ratio);
  const DescriptionSettings& how = f.description;
  w.Put<uint32_t>(static_cast<uint32_t>(how.pooling_windows));
  w.Put<float>(how.pooling_windows > 1 ? how.pooling_step : 0.0f);
  w.Put<uint32_t>(static_cast<uint32_t>(how.frames));
  w.PadTo(64);
  w.Append(f.model_id.data(), f.model_id.size());
  w.PadTo(kHeaderSize);
  for (const Keypoint& kp : f.keypoints) {
    w.Put(kp.x); w.Put(kp.y); w.Put(kp.scale); w.Put(kp.orientation); w.Put(kp.response);
    w.Put(kp.octave);
    w.Put(kp.shape_xx); w.Put(kp.shape_xy); w.Put(kp.shape_yy);
  }
  if (n > 0) {
    cv::Mat c = d.isContinuous() ? d : d.clone();
    w.Append(c.data, c.total() * c.elemSize());
  }
  uint64_t sum = Fnv1a64(w.bytes().data(), w.size());
  w.Put(sum);
  WriteFileAtomic(path, w.bytes().data(), w.size());
}

FeatureSet ParseFeatureFile(const uint8_t* data, size_t size, const std::string& name) {
  ByteReader r(data, size, name);
  char magic[8];
  Check(size > 0, name + ": empty file");
  Check(size >= sizeof(magic), name + ": not a geodesc feature file (too short)");
  r.Read(magic, sizeof(magic));
  Check(std::memcmp(magic, kFeatureFileMagic, sizeof(magic)) == 0, name + ": not a geodesc feature file (bad magic)");
  Check(size >= kHeaderSize + 8, name + ": truncated feature file header");
  uint32_t version = r.Get<uint32_t>();
  Check(version == 1 || version == kFeatureFileVersion,
        name + ": feature file version " + std::to_string(version) + ", this build reads version 1 or " +
            std::to_string(kFeatureFileVersion));
  const bool v1 = version == 1;
  const size_t record = v1 ? kKeypointBytesV1 : kKeypointBytes;
  uint32_t n = r.Get<uint32_t>(), dim = r.Get<uint32_t>(), dtype = r.Get<uint32_t>();
  uint32_t kind = r.Get<uint32_t>(), width = r.Get<uint32_t>(), height = r.Get<uint32_t>();
  Check(dtype <= 1, name + ": unknown descriptor dtype " + std::to_string(dtype));
  Check(kind <= 4, name + ": unknown descriptor kind " + std::to_string(kind));
  Check(dim >= 1 && dim <= 4096, name + ": implausible descriptor dimension " + std::to_string(dim));
  const size_t elem = dtype == 1 ? 1 : 4;
  const uint64_t expected = kHeaderSize + uint64_t{n} * record + uint64_t{n} * dim * elem + 8;
  Check(expected == size, name + ": file is " + std::to_string(size) + " bytes, header says " +
                              std::to_string(expected) + " (truncated or damaged)");
  uint64_t stored;
  std::memcpy(&stored, data + size - 8, 8);
  Check(stored == Fnv1a64(data, size - 8), name + ": checksum mismatch (damaged file)");

  FeatureSet f;
  f.image_width = static_cast<int>(width);
  f.image_height = static_cast<int>(height);
  f.kind = static_cast<DescriptorKind>(kind);
  // Offset 36: the model's calibrated ratio; files before it hold 0 there (unknown).
  const float ratio = r.Get<float>();
  f.model_ratio = ratio > 0 && ratio < 1 ? ratio : 0;
  // Offsets 40-51: how the patches were described; files before it hold zeros
  // there, and were described on one window with SIFT's frames.
  const uint32_t windows = r.Get<uint32_t>();
  const float step = r.Get<float>();
  const uint32_t frames = r.Get<uint32_t>();  // version 1: flags
  Check(windows <= kMaxPoolingWindows, name + ": implausible pooling window count " + std::to_string(windows));
  Check(std::isfinite(step) && (windows > 1 ? step > 0 : step == 0),
        name + ": pooling step does not fit its window count (damaged file)");
  if (v1) {
    Check((frames & ~kAffineShapeFlagV1) == 0, name + ": unknown description flags " + std::to_string(frames));
    // Version 1's only affine frames were Baumberg's.
    f.description.frames = (frames & kAffineShapeFlagV1) != 0 ? FrameMethod::kBaumberg : FrameMethod::kSift;
  } else {
    Check(IsValidFrameMethod(frames),
          name + ": unknown frame method " + std::to_string(frames) + " (a newer geodesc's file, or damaged)");
    f.description.frames = static_cast<FrameMethod>(frames);
  }
  f.description.pooling_windows = windows == 0 ? 1 : static_cast<int>(windows);
  f.description.pooling_step = step;
  r.Seek(64);
  const char* id = reinterpret_cast<const char*>(r.Skip(kModelIdSize));
  f.model_id.assign(id, strnlen(id, kModelIdSize));
  // Ids are printed and compared as text (model ids are 16 hex digits).
  Check(std::all_of(f.model_id.begin(), f.model_id.end(), [](char c) { return c >= 0x20 && c < 0x7f; }),
        name + ": model id is not printable text (damaged file)");
  f.keypoints.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Keypoint& kp = f.keypoints[i];
    kp.x = r.Get<float>(); kp.y = r.Get<float>(); kp.scale = r.Get<float>();
    kp.orientation = r.Get<float>(); kp.response = r.Get<float>(); kp.octave = r.Get<int32_t>();
    Check(std::isfinite(kp.x) && std::isfinite(kp.y) && std::isfinite(kp.scale) &&
              std::isfinite(kp.orientation),
          name + ": non-finite keypoint values");
    if (v1) continue;  // the identity shape
    kp.shape_xx = r.Get<float>(); kp.shape_xy = r.Get<float>(); kp.shape_yy = r.Get<float>();
    Check(HasValidShape(kp), name + ": keypoint " + std::to_string(i) +
                                 " has an affine shape that is not positive definite (damaged file)");
  }
  f.descriptors = cv::Mat(static_cast<int>(n), static_cast<int>(dim), dtype == 1 ? CV_8U : CV_32F);
  if (n > 0) r.Read(f.descriptors.data, size_t{n} * dim * elem);
  CheckFiniteDescriptors(f.descriptors, name);
  return f;
}

FeatureSet ReadFeatureFile(const std::string& path) {
  std::vector<uint8_t> bytes = ReadFileBytes(path);
  return ParseFeatureFile(bytes.data(), bytes.size(), path);
}

bool IsFeatureFile(const std::string& path) {
  if (fs::path(path).extension() == ".gdf") return true;
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, sizeof(magic));
  return in.gcount() == 8 && std::memcmp(magic, kFeatureFileMagic, 8) == 0;
}

std::vector<std::string> FeatureDirectoryImages(const std::string& dir) {
  std::error_code ec;
  Check(fs::is_directory(dir, ec), dir + ": no such feature directory");
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string file = e.path().filename().string();
    if (e.is_regular_file(ec) && file.size() > 4 && file.compare(file.size() - 4, 4, ".gdf") == 0)
      names.push_back(file.substr(0, file.size() - 4));
  }
  std::sort(names.begin(), names.end());
  Check(!names.empty(), dir + ": no .gdf feature files (run geodesc extract --out " + dir + ")");
  return names;
}

}  // namespace geodesc
