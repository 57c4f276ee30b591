#include "dataset/scene_dataset.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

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
  Check(version == kSceneDatasetVersion, path + ": patch file version " + std::to_string(version));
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

void WriteSceneDataset(const std::string& dir, const SceneDataset& scene, const std::vector<uint8_t>& pixels) {
  const size_t count = scene.records.size();
  Check(pixels.size() == count * 32 * 32, dir + ": patch pixel count does not match the records");
  fs::create_directories(dir);
  const uint64_t sum = Fnv1a64(pixels.data(), pixels.size());
  {
    AtomicFile file((fs::path(dir) / "patches.bin").string());
    ByteWriter h;
    h.Append(kPatchMagic, 8);
    h.Put<uint32_t>(kSceneDatasetVersion);
    h.Put<uint32_t>(static_cast<uint32_t>(count));
    h.Put<uint32_t>(32);
    h.Put<uint32_t>(0);
    h.Put<uint64_t>(sum);
    h.PadTo(kPatchHeader);
    file.Write(h.bytes().data(), h.size());
    file.Write(pixels.data(), pixels.size());
    file.Commit();
  }
  nlohmann::json header = {{"name", scene.name}, {"images", scene.images}, {"window_k", scene.window_k},
                           {"level_blur", scene.level_blur}, {"patch_count", count}, {"patch_checksum", sum}, {"pairs", scene.pairs.size()}};
  std::string json = header.dump();
  ByteWriter w;
  w.Append(kIndexMagic, 8);
  w.Put<uint32_t>(kSceneDatasetVersion);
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
  Check(version == kSceneDatasetVersion, name + ": scene index version " + std::to_string(version) +
                                             ", this build reads " + std::to_string(kSceneDatasetVersion));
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
  Check(r.remaining() == 0, name + ": trailing bytes after the pair table");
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

}  // namespace geodesc
