// A prepared training scene (docs/FILE_FORMATS.md): every kept observation of
// every kept 3D point as a raw uint8 32x32 patch, plus the match sets (paper
// §3.4): for each image pair, its correspondences with their patch similarity.
//
// Two files per scene directory:
//   patches.bin  64-byte header (magic "GDPATCH\1", u32 version, u32 count,
//                u32 patch size, u64 FNV-1a of the pixel data) then count x
//                size x size uint8, row-major: memory-mappable.
//   index.bin    magic "GDINDEX\1", u32 version, u32 JSON bytes, JSON (scene
//                name, images, patch count and checksum, window k, level
//                blur), then the
//                binary tables (observations, pairs, correspondences), then a
//                u64 FNV-1a of everything before it.
// The index records the patch file's count and checksum: a mismatched or
// truncated pair of files is an error when read.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace geodesc {

constexpr uint32_t kSceneDatasetVersion = 1;

struct PatchRecord {
  uint32_t image;       // index into SceneDataset::images
  uint32_t point;       // 3D point (track) index, dense within the scene
  float x, y, scale, orientation;
};

struct Correspondence {
  uint32_t patch_a;     // index into the patch array (image_a's observation)
  uint32_t patch_b;     // image_b's observation of the same point
  float s_patch;        // geometric patch similarity, paper Eq. (2)
};

struct ImagePairSet {
  uint32_t image_a, image_b;
  float s_image;        // mean s_patch over the pair
  bool too_similar;     // s_image above the threshold (0.85): excluded by default
  std::vector<Correspondence> correspondences;
};

// Read-only view of a patches.bin file (memory-mapped).
class PatchArray {
 public:
  static std::shared_ptr<PatchArray> Open(const std::string& path, bool verify_checksum);
  ~PatchArray();
  const uint8_t* patch(size_t i) const { return data_ + i * patch_size_ * patch_size_; }
  size_t size() const { return count_; }
  int patch_size() const { return patch_size_; }
  uint64_t checksum() const { return checksum_; }

 private:
  PatchArray() = default;
  const uint8_t* data_ = nullptr;
  void* map_ = nullptr;
  size_t map_bytes_ = 0;
  size_t count_ = 0;
  int patch_size_ = 32;
  uint64_t checksum_ = 0;
};

struct SceneDataset {
  std::string name;
  std::vector<std::string> images;
  double window_k = 0;
  double level_blur = 1.0;            // PatchSamplerOptions::level_blur of the patches (1 if unrecorded)
  std::vector<PatchRecord> records;   // one per patch
  std::vector<ImagePairSet> pairs;
  std::shared_ptr<PatchArray> patches;
  nlohmann::json summary;             // the scene's summary.json contents

  size_t num_points() const;
};

// Writes patches.bin (from `pixels`, count x 32 x 32) and index.bin atomically.
void WriteSceneDataset(const std::string& dir, const SceneDataset& scene, const std::vector<uint8_t>& pixels);
SceneDataset ReadSceneDataset(const std::string& dir, bool verify_checksum = true);
// Parses an index.bin image; used by the reader and the fuzz target.
SceneDataset ParseSceneIndex(const uint8_t* data, size_t size, const std::string& name);

}  // namespace geodesc
