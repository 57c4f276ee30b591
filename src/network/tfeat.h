// TFeat (Balntas et al., BMVC 2016), the published learned descriptor that
// every benchmark shows beside SIFT, RootSIFT and ours. The network is the
// authors' (vbalnt/tfeat, tfeat_model.py): InstanceNorm -> conv 7x7 (1->32)
// -> tanh -> max-pool 2 -> conv 6x6 (32->64) -> tanh -> linear 4096->128 ->
// tanh, on raw 32x32 patches. Its weights are the authors' Liberty model, a
// PyTorch state dict (legacy or zip torch.save format) read from
// ../shared/models and never committed.
//
// The network itself does not normalise; we return unit rows (as every other
// descriptor here) so that the matcher's distances (2 - 2 a.b) apply.
// docs/RESULTS.md measures what that costs against the raw output.
#pragma once

#include <memory>
#include <string>

#include "features/patch_sampler.h"
#include "network/descriptor_network.h"

namespace geodesc {

// The window of its keypoint patches: HPatches' (a region of 5 sigma either
// side, as the 65x65 patches TFeat's published HPatches figures are measured
// on, and as eval hpatches-make cuts them). The authors' OpenCV demo crops 3 x
// KeyPoint::size = 6 sigma instead; on graf 1-3 that gave half the correct
// matches of this window (249 against 500 at ratio 0.8, docs/RESULTS.md).
constexpr double kTfeatWindowK = 10.606;

// How keypoint patches are cut for TFeat: raw values in that window, from the
// level whose blur is 0.75 patch pixels. The authors crop from the full image
// and resize; this is that sharpness without the aliasing (the sampler's
// default, a blur of sigma, would be 3 patch pixels here).
PatchSamplerOptions TfeatSamplerOptions();

// GEODESC_TFEAT_WEIGHTS if set, else ../shared/models/tfeat-liberty.params
// beside the source tree; the path is returned even when the file is missing
// (TfeatNetwork then says so).
std::string DefaultTfeatWeightsPath();

class TfeatNetwork {
 public:
  // Throws Error (one line, naming the path) when the file is missing or is
  // not the expected state dict. `weights_path` empty: the default.
  explicit TfeatNetwork(const std::string& weights_path = "", const NetworkOptions& options = {},
                        bool normalize = true);
  ~TfeatNetwork();
  TfeatNetwork(TfeatNetwork&&) noexcept;
  TfeatNetwork& operator=(TfeatNetwork&&) noexcept;

  // `count` raw 32x32 patches (values 0..255, row-major floats) -> `out`,
  // count x 128 floats (unit rows when normalising).
  void Describe(const float* patches, size_t count, float* out) const;

  // "tfeat-" and the first 10 hex digits of the weights file's checksum: what
  // feature files record as the model that made them.
  const std::string& id() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace geodesc
