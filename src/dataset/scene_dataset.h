// A prepared training scene (docs/FILE_FORMATS.md): every kept observation of
// every kept 3D point as a raw uint8 32x32 patch, plus the match sets (paper
// §3.4): for each image pair, its correspondences with their patch similarity.
//
// Files per scene directory:
//   patches.bin  64-byte header (magic "GDPATCH\1", u32 version, u32 count,
//                u32 patch size, u64 FNV-1a of the pixel data) then count x
//                size x size uint8, row-major: memory-mappable.
//   crops.bin    (index version 2, optional) the same layout: wider crops.
//   index.bin    magic "GDINDEX\1", u32 version, u32 JSON bytes, JSON (scene
//                name, images, patch count and checksum, window k, level
//                blur, crop size, span and checksum), then the
//                binary tables (observations, pairs, correspondences, and
//                in version 2 patch geometry), then a
//                u64 FNV-1a of everything before it.
// The index records the patch files' counts and checksums: a mismatched or
// truncated set of files is an error when read.
//
// Version 2 adds what training keypoint frames needs, and nothing the
// descriptor trainer reads: per patch the Jacobian of its point's local plane
// into its image and the keypoint's frame (so that the true relative affine
// transform of two patches of a point is known), and optionally crops.bin,
// wider crops that a frame can be applied to and a patch re-cut from.
// Version 1 still reads, without them.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace geodesc {

// The index.bin version written when a scene has patch geometry (1 without:
// what the descriptor trainer needs, as before); both read.
constexpr uint32_t kSceneDatasetVersion = 2;
// patches.bin and crops.bin: one layout, unchanged by index version 2.
constexpr uint32_t kPatchFileVersion = 1;

struct PatchRecord {
  uint32_t image;       // index into SceneDataset::images
  uint32_t point;       // 3D point (track) index, dense within the scene
  float x, y, scale, orientation;
};

// Index version 2, one per patch. Both matrices row-major [a b; c d].
struct PatchGeometry {
  // d image / d plane at the point: pixels per scene unit along an orthonormal
  // basis of the point's tangent plane shared by all its patches
  // (sfm/plane_jacobian.h). All zero where unknown (not finite).
  float plane[4];
  // The keypoint's frame, scale x KeypointFrame (features/patch_sampler.h):
  // the 32x32 patch is image point (x, y) + (window_k / 2) x frame x (u, v),
  // (u, v) in [-1, 1)^2.
  float frame[4];
  // How far the point's neighbours are from a plane (NormalResult's
  // surface_variation: 0 on a plane, 1/3 isotropic): large on creases and
  // corners, where the fitted plane is not the surface of either side.
  float surface_variation;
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
  // Version 2: one per record (empty in a version 1 scene).
  std::vector<PatchGeometry> geometry;
  // Wide crops (crops.bin, opened by OpenWideCrops): crop_size^2 pixels
  // covering crop_span x window_k sigma, centred on the keypoint in its frame
  // as the patch is (keypoint at pixel (crop_size / 2, crop_size / 2)); 0: none.
  int crop_size = 0;
  double crop_span = 0;
  // Their level's blur in keypoint sigmas (WideCropSampler: 0.75 crop pixels);
  // crops written before it was recorded were cut at level_blur.
  double crop_blur = 0;
  uint64_t crop_checksum = 0;               // of crops.bin's pixels, as the index names it
  uint32_t version = kSceneDatasetVersion;  // of the index read
  std::string index_path;                   // the index read, for messages (empty: built in memory)

  size_t num_points() const;
};

// Writes patches.bin (from `pixels`, count x 32 x 32), crops.bin (from
// `crops`, count x crop_size^2, when crop_size > 0) and index.bin atomically,
// index.bin last: version 2 when the scene has geometry, else version 1.
void WriteSceneDataset(const std::string& dir, const SceneDataset& scene, const std::vector<uint8_t>& pixels,
                       const std::vector<uint8_t>& crops = {});
// Reads index.bin and maps patches.bin; crops.bin is left alone (OpenWideCrops).
SceneDataset ReadSceneDataset(const std::string& dir, bool verify_checksum = true);
// Parses an index.bin image; used by the reader and the fuzz target.
SceneDataset ParseSceneIndex(const uint8_t* data, size_t size, const std::string& name);

// For trainers of keypoint frames: a one-line Error naming the scene's
// index.bin unless it holds patch geometry (version 2).
void RequirePatchGeometry(const SceneDataset& scene);
// Maps the scene's crops.bin, checked against the index; a one-line Error
// naming the file when the scene has none (version 1, or prepared with crop
// size 0) or it does not belong to the index.
std::shared_ptr<PatchArray> OpenWideCrops(const SceneDataset& scene, bool verify_checksum = true);

// The local affine map from patch a's image to patch b's image at their point,
// J_b J_a^-1 (image pixels to image pixels). Throws Error unless the scene has
// geometry, both patches show one point and both Jacobians are known.
Eigen::Matrix2d RelativeImageAffine(const SceneDataset& scene, uint32_t a, uint32_t b);
// The same in the two patches' own coordinates, F_b^-1 J_b J_a^-1 F_a with F
// the keypoint frames: the identity when the detected frames already agree;
// what a frame network's output should make of it.
Eigen::Matrix2d RelativePatchAffine(const SceneDataset& scene, uint32_t a, uint32_t b);

}  // namespace geodesc
