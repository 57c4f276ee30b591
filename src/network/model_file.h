// The .gdm model file: the L2-Net tower's weights plus metadata, versioned and
// checksummed (docs/FILE_FORMATS.md). Reading and writing it needs no LibTorch.
//
//   offset  size  field
//   0       8     magic "GDMODEL\x1a"
//   8       4     u32 format version (1)
//   12      4     u32 J, bytes of the JSON header
//   16      J     JSON: architecture, patch_size, window_k, level_blur (absent
//                 in older files: 1), standardization,
//                 descriptor_dim, card (free-form training summary), tensors:
//                 [{name, shape, dtype ("f32"|"f16"), offset, bytes}]
//   ...           zero padding to a multiple of 64
//   B       ...   tensor data (offsets relative to B)
//   end-8   8     u64 FNV-1a checksum of all preceding bytes
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace geodesc {

constexpr uint32_t kModelFileVersion = 1;
constexpr const char* kL2NetArchitecture = "l2net-v1";

struct TensorData {
  std::vector<int64_t> shape;
  std::vector<float> values;  // always float32 in memory
  int64_t numel() const;
};

struct ModelFile {
  std::string architecture = kL2NetArchitecture;
  int patch_size = 32;
  double window_k = 12.0;
  // The scale-space blur its training patches were sampled at, in keypoint
  // sigmas (PatchSamplerOptions::level_blur); extraction samples the same.
  double level_blur = 1.0;
  std::string standardization = "per-patch zero mean, unit std (population), eps 1e-8";
  int descriptor_dim = 128;
  nlohmann::json card = nlohmann::json::object();  // training summary, free form
  std::map<std::string, TensorData> tensors;
  // Checksum of the file it was read from (hex), the model's identity in
  // feature files. Empty for a model not yet written.
  std::string id;

  // True when the file stored its weights as float16 (rewriting keeps it so).
  bool stored_half = false;

  // The card's fields that other code reads ("" / 0 for a card without them).
  std::string name() const;
  int steps() const;
  // The ratio-test threshold calibrated for this model (card "matching_ratio",
  // written by `eval ratio --store-in` when scripts/ship_model.sh ships it):
  // the ratio at which its precision equals SIFT's at Lowe's 0.8 on held-out
  // data. 0 for a card without a valid one (older files: matching falls back
  // to 0.89, pair_matcher.h).
  float matching_ratio() const;
};

// Writes atomically; `half` stores tensors as float16 (BatchNorm statistics
// stay float32: running variances can exceed the half range).
void WriteModelFile(const std::string& path, const ModelFile& model, bool half);
ModelFile ReadModelFile(const std::string& path);
ModelFile ParseModelFile(const uint8_t* data, size_t size, const std::string& name);
// Each conv layer's weight RMS over the RMS it starts from (LibTorch's
// default Conv2d init, kaiming-uniform with a = sqrt(5): 1 / sqrt(3 fan_in)),
// in layer order: conv0 .. conv6 for l2net-v1. Every layer before the L2 norm is
// scale-invariant (non-affine BN, or the norm itself), so a shrinking weight
// means a growing effective step (docs/results/study/CONCLUSION.md).
std::vector<std::pair<std::string, double>> ConvWeightScales(const ModelFile& model);

// A model's id: its checksum as 16 hex digits, zero-padded.
std::string ModelIdFromChecksum(uint64_t checksum);

// The tensors an l2net-v1 model must hold, with their shapes.
std::map<std::string, std::vector<int64_t>> L2NetTensorShapes();
// Checks names, shapes and finiteness against L2NetTensorShapes(); throws Error.
void ValidateL2Net(const ModelFile& model, const std::string& name);

// A model file holding a freshly initialised (untrained) tower, for tests and
// speed benchmarks (implemented with LibTorch's initialisers in l2net.cc).
ModelFile RandomL2NetModel(uint64_t seed, double window_k);

// The default model shipped with geodesc (models/geodesc.gdm), located next to
// the executable's install prefix or in the source tree; empty if none.
std::string DefaultModelPath();

// The patch window (window_k) of the default model (DefaultModelPath(), so
// $GEODESC_MODEL where set): training data is cut at it by default (`geodesc
// prepare`, `prepare-warps`) so that new scenes mix with each other and with
// the data that model learned from (the trainer refuses scenes of different
// windows). kReferenceWindowK, the shipped model's, where no model is found.
double DefaultModelWindowK();

}  // namespace geodesc
