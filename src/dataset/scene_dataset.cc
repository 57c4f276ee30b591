#include "dataset/scene_dataset.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "util/atomic_file.h"
#include "util/binary_io.h"
#include "util/checksum.h"
#include "util/error.h"
#include "util/json_number.h"

namespace geodesc {
namespace fs = std::filesystem;

namespace {
const char kPatchMagic[8] = {'G', 'D', 'P', 'A', 'T', 'C', 'H', '\1'};
const char kIndexMagic[8] = {'G', 'D', 'I', 'N', 'D', 'E', 'X', '\1'};
constexpr size_t kPatchHeader = 64;
static_assert(sizeof(PatchRecord) == 24 && sizeof(Correspondence) == 12 && sizeof(PatchGeometry) == 36,
              "the index's record layouts (docs/FILE_FORMATS.md)");
}  // namespace

size_t SceneDataset::num_points() const {
  uint32_t m = 0;
  for (const PatchRecord& r : records) m = std::max(m, r.point + 1);
  return m;
}

std::shared_ptr<PatchArray> PatchArray::Open(const std::string& path, bool verify_checksum) {
  int fd = ::open(path.c_str(), O_RDONLY);
  Check(fd >= 0, path + ": cannot open patch file");
  struct stat st;
  ::fstat(fd, &st);
  size_t bytes = static_cast<size_t>(st.st_size);
  if (bytes < kPatchHeader) {
    ::close(fd);
    throw Error(path + ": truncated patch file");
  }
  void* map = ::mmap(nullptr, bytes, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  Check(map != MAP_FAILED, path + ": cannot map patch file");
  std::shared_ptr<PatchArray> a(new PatchArray());
  a->map_ = map;
  a->map_bytes_ = bytes;
  const uint8_t* p = static_cast<const uint8_t*>(map);
  Check(std::memcmp(p, kPatchMagic, 8) == 0, path + ": not a geodesc patch file");
  uint32_t version, count, size;
  std::memcpy(&version, p + 8, 4);
  std::memcpy(&count, p + 12, 4);
  std::memcpy(&size, p + 16, 4);
  std::memcpy(&a->checksum_, p + 24, 8);
  Check(version == kPatchFileVersion, path + ": patch file version " + std::to_string(version));
  Check(size >= 4 && size <= 256, path + ": bad patch size");
  Check(bytes == kPatchHeader + uint64_t{count} * size * size,
        path + ": file size does not match its patch count (truncated?)");
  a->count_ = count;
  a->patch_size_ = static_cast<int>(size);
  a->data_ = p + kPatchHeader;
  if (verify_checksum) {
    Check(Fnv1a64(a->data_, bytes - kPatchHeader) == a->checksum_, path + ": patch data checksum mismatch");
  }
  return a;
}

PatchArray::~PatchArray() {
  if (map_) ::munmap(map_, map_bytes_);
}

namespace {

// patches.bin and crops.bin; returns the checksum of the pixels.
uint64_t WritePatchFile(const std::string& path, const std::vector<uint8_t>& pixels, size_t count, int size) {
  const uint64_t sum = Fnv1a64(pixels.data(), pixels.size());
  AtomicFile file(path);
  ByteWriter h;
  h.Append(kPatchMagic, 8);
  h.Put<uint32_t>(kPatchFileVersion);
  h.Put<uint32_t>(static_cast<uint32_t>(count));
  h.Put<uint32_t>(static_cast<uint32_t>(size));
  h.Put<uint32_t>(0);
  h.Put<uint64_t>(sum);
  h.PadTo(kPatchHeader);
  file.Write(h.bytes().data(), h.size());
  file.Write(pixels.data(), pixels.size());
  file.Commit();
  return sum;
}

bool ValidCropSize(int size) { return size == 0 || (size >= 4 && size <= 256 && size % 2 == 0); }

std::string IndexName(const SceneDataset& scene) {
  return scene.index_path.empty() ? "scene " + scene.name : scene.index_path;
}

Eigen::Matrix2d Matrix(const float m[4]) {
  Eigen::Matrix2d out;
  out << m[0], m[1], m[2], m[3];
  return out;
}

}  // namespace

void WriteSceneDataset(const std::string& dir, const SceneDataset& scene, const std::vector<uint8_t>& pixels,
                       const std::vector<uint8_t>& crops) {
  const size_t count = scene.records.size();
  Check(pixels.size() == count * 32 * 32, dir + ": patch pixel count does not match the records");
  // Version 2 when there is anything of it to write (an empty scene without crops is version 1).
  const bool geometry = !scene.geometry.empty() || scene.crop_size > 0;
  Check(!geometry || scene.geometry.size() == count, dir + ": patch geometry count does not match the records");
  Check(ValidCropSize(scene.crop_size), dir + ": wide crop size must be 0 or even in [4, 256]");
  Check(scene.crop_size == 0 || (std::isfinite(scene.crop_span) && scene.crop_span > 0 &&
                                 std::isfinite(scene.crop_blur) && scene.crop_blur > 0),
        dir + ": wide crops need a positive span and blur");
  for (const PatchGeometry& g : scene.geometry)  // what the reader refuses is never written
    Check(Matrix(g.plane).allFinite() && Matrix(g.frame).allFinite() && Matrix(g.frame).determinant() > 0 &&
              g.surface_variation >= 0 && g.surface_variation <= 1,
          dir + ": non-finite patch geometry or a degenerate keypoint frame");
  const size_t crop_area = static_cast<size_t>(scene.crop_size) * scene.crop_size;
  Check(crops.size() == count * crop_area, dir + ": wide crop pixel count does not match the records");
  fs::create_directories(dir);
  const std::string crop_path = (fs::path(dir) / "crops.bin").string();
  uint64_t crop_sum = 0;
  if (scene.crop_size > 0) {
    crop_sum = WritePatchFile(crop_path, crops, count, scene.crop_size);
  } else {
    std::error_code ec;
    fs::remove(crop_path, ec);  // an earlier run's, which this index does not name
  }
  const uint64_t sum = WritePatchFile((fs::path(dir) / "patches.bin").string(), pixels, count, 32);
  nlohmann::json header = {{"name", scene.name}, {"images", scene.images}, {"window_k", scene.window_k},
                           {"level_blur", scene.level_blur}, {"patch_count", count}, {"patch_checksum", sum}, {"pairs", scene.pairs.size()}};
  if (geometry) {
    header["crop_size"] = scene.crop_size;
    header["crop_span"] = scene.crop_span;
    header["crop_blur"] = scene.crop_size > 0 ? scene.crop_blur : 0.0;
    header["crop_checksum"] = crop_sum;
  }
  std::string json = header.dump();
  ByteWriter w;
  w.Append(kIndexMagic, 8);
  w.Put<uint32_t>(geometry ? kSceneDatasetVersion : 1);
  w.Put<uint32_t>(static_cast<uint32_t>(json.size()));
  w.Append(json.data(), json.size());
  w.Put<uint64_t>(count);
  for (const PatchRecord& r : scene.records) w.Append(&r, sizeof(PatchRecord));
  w.Put<uint64_t>(scene.pairs.size());
  for (const ImagePairSet& p : scene.pairs) {
    w.Put(p.image_a); w.Put(p.image_b); w.Put(p.s_image);
    w.Put<uint32_t>(p.too_similar ? 1 : 0);
    w.Put<uint64_t>(p.correspondences.size());
    for (const Correspondence& c : p.correspondences) w.Append(&c, sizeof(Correspondence));
  }
  if (geometry) {
    w.Put<uint64_t>(count);
    for (const PatchGeometry& g : scene.geometry) w.Append(&g, sizeof(PatchGeometry));
  }
  w.Put(Fnv1a64(w.bytes().data(), w.size()));
  WriteFileAtomic((fs::path(dir) / "index.bin").string(), w.bytes().data(), w.size());
  if (!scene.summary.is_null())
    WriteFileAtomic((fs::path(dir) / "summary.json").string(), scene.summary.dump(2) + "\n");
}

SceneDataset ParseSceneIndex(const uint8_t* data, size_t size, const std::string& name) {
  Check(size >= 24 && std::memcmp(data, kIndexMagic, 8) == 0, name + ": not a geodesc scene index");
  uint64_t stored;
  std::memcpy(&stored, data + size - 8, 8);
  Check(stored == Fnv1a64(data, size - 8), name + ": checksum mismatch (truncated or damaged)");
  ByteReader r(data, size - 8, name);
  r.Skip(8);
  uint32_t version = r.Get<uint32_t>();
  Check(version == 1 || version == 2, name + ": scene index version " + std::to_string(version) +
                                          ", this build reads 1 and 2");
  uint32_t json_bytes = r.Get<uint32_t>();
  const char* text = reinterpret_cast<const char*>(r.Skip(json_bytes));
  SceneDataset scene;
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(text, text + json_bytes);
    scene.name = header.at("name").get<std::string>();
    scene.images = header.at("images").get<std::vector<std::string>>();
    scene.window_k = header.at("window_k").get<double>();
    scene.level_blur = header.value("level_blur", 1.0);  // scenes prepared before it was recorded
    if (version >= 2) {
      scene.crop_size = header.at("crop_size").get<int>();
      scene.crop_span = header.at("crop_span").get<double>();
      scene.crop_blur = scene.crop_size > 0 ? header.value("crop_blur", scene.level_blur) : 0.0;
      scene.crop_checksum = JsonInteger<uint64_t>(header.at("crop_checksum"), name + ": crop_checksum");
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(name + ": malformed scene header (" + e.what() + ")");
  }
  uint64_t count = r.Get<uint64_t>();
  Check(count <= r.remaining() / sizeof(PatchRecord), name + ": record count beyond end of file");
  scene.records.resize(count);
  r.Read(scene.records.data(), count * sizeof(PatchRecord));
  for (const PatchRecord& rec : scene.records) {
    Check(rec.image < scene.images.size(), name + ": observation of an unknown image");
    Check(std::isfinite(rec.x) && std::isfinite(rec.y) && std::isfinite(rec.scale), name + ": non-finite keypoint");
  }
  uint64_t pairs = r.Get<uint64_t>();
  Check(pairs <= r.remaining() / 20, name + ": pair count beyond end of file");
  scene.pairs.resize(pairs);
  for (ImagePairSet& p : scene.pairs) {
    p.image_a = r.Get<uint32_t>();
    p.image_b = r.Get<uint32_t>();
    p.s_image = r.Get<float>();
    p.too_similar = r.Get<uint32_t>() != 0;
    uint64_t n = r.Get<uint64_t>();
    Check(p.image_a < scene.images.size() && p.image_b < scene.images.size(), name + ": pair of unknown images");
    Check(n <= r.remaining() / sizeof(Correspondence), name + ": correspondence count beyond end of file");
    p.correspondences.resize(n);
    r.Read(p.correspondences.data(), n * sizeof(Correspondence));
    for (const Correspondence& c : p.correspondences)
      Check(c.patch_a < count && c.patch_b < count, name + ": correspondence to an unknown patch");
  }
  if (version >= 2) {
    Check(ValidCropSize(scene.crop_size) &&
              (scene.crop_size == 0 || (std::isfinite(scene.crop_span) && scene.crop_span > 0 &&
                                        std::isfinite(scene.crop_blur) && scene.crop_blur > 0)),
          name + ": bad wide crop size or span");
    Check(r.Get<uint64_t>() == count, name + ": patch geometry count differs from the record count");
    Check(count <= r.remaining() / sizeof(PatchGeometry), name + ": patch geometry beyond end of file");
    scene.geometry.resize(count);
    r.Read(scene.geometry.data(), count * sizeof(PatchGeometry));
    for (const PatchGeometry& g : scene.geometry) {
      Check(Matrix(g.plane).allFinite() && Matrix(g.frame).allFinite() && Matrix(g.frame).determinant() > 0 &&
                g.surface_variation >= 0 && g.surface_variation <= 1,
            name + ": non-finite patch geometry or a degenerate keypoint frame");
    }
  }
  Check(r.remaining() == 0, name + ": trailing bytes after the " + (version >= 2 ? "geometry" : "pair") + " table");
  scene.version = version;
  scene.index_path = name;
  scene.summary = header;
  return scene;
}

SceneDataset ReadSceneDataset(const std::string& dir, bool verify_checksum) {
  std::string index_path = (fs::path(dir) / "index.bin").string();
  std::vector<uint8_t> bytes = ReadFileBytes(index_path);
  SceneDataset scene = ParseSceneIndex(bytes.data(), bytes.size(), index_path);
  nlohmann::json header = scene.summary;
  scene.patches = PatchArray::Open((fs::path(dir) / "patches.bin").string(), verify_checksum);
  Check(scene.patches->size() == scene.records.size() &&
            scene.patches->checksum() == JsonInteger<uint64_t>(header["patch_checksum"], index_path + ": patch_checksum"),
        dir + ": patches.bin does not belong to index.bin (count or checksum differs)");
  std::error_code ec;
  std::string summary_path = (fs::path(dir) / "summary.json").string();
  scene.summary = fs::exists(summary_path, ec) ? nlohmann::json::parse(ReadFileText(summary_path), nullptr, false)
                                               : nlohmann::json::object();
  return scene;
}

void RequirePatchGeometry(const SceneDataset& scene) {
  Check(scene.version >= 2 && scene.geometry.size() == scene.records.size(),
        IndexName(scene) + ": no patch planes or keypoint frames (scene index version " +
            std::to_string(scene.version) + "; prepare the scene again to add them)");
}

std::shared_ptr<PatchArray> OpenWideCrops(const SceneDataset& scene, bool verify_checksum) {
  RequirePatchGeometry(scene);
  Check(scene.crop_size > 0, IndexName(scene) + ": prepared without wide crops (crop size 0)");
  Check(!scene.index_path.empty(), IndexName(scene) + ": not read from a directory, no crops.bin to open");
  const std::string path = (fs::path(scene.index_path).parent_path() / "crops.bin").string();
  std::error_code ec;
  Check(fs::exists(path, ec), path + ": missing (the wide crops " + scene.index_path + " names)");
  std::shared_ptr<PatchArray> crops = PatchArray::Open(path, verify_checksum);
  Check(crops->size() == scene.records.size() && crops->patch_size() == scene.crop_size &&
            crops->checksum() == scene.crop_checksum,
        path + ": does not belong to " + scene.index_path + " (count, size or checksum differs)");
  return crops;
}

Eigen::Matrix2d RelativeImageAffine(const SceneDataset& scene, uint32_t a, uint32_t b) {
  RequirePatchGeometry(scene);
  Check(a < scene.records.size() && b < scene.records.size(), IndexName(scene) + ": no patch " +
                                                                  std::to_string(std::max(a, b)));
  Check(scene.records[a].point == scene.records[b].point,
        IndexName(scene) + ": patches " + std::to_string(a) + " and " + std::to_string(b) + " show different points");
  const Eigen::Matrix2d ja = Matrix(scene.geometry[a].plane), jb = Matrix(scene.geometry[b].plane);
  Check(ja.determinant() != 0 && jb.determinant() != 0,
        IndexName(scene) + ": the plane of patch " + std::to_string(ja.determinant() != 0 ? b : a) + " is unknown");
  return jb * ja.inverse();
}

Eigen::Matrix2d RelativePatchAffine(const SceneDataset& scene, uint32_t a, uint32_t b) {
  const Eigen::Matrix2d image = RelativeImageAffine(scene, a, b);
  return Matrix(scene.geometry[b].frame).inverse() * image * Matrix(scene.geometry[a].frame);
}

}  // namespace geodesc
