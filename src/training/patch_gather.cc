#include "training/patch_gather.h"

namespace geodesc {

torch::Tensor GatherPatches(const std::vector<SceneDataset>& scenes, const std::vector<PatchRef>& refs,
                            const std::vector<int>* transforms, const AugmentationOptions& aug, std::mt19937_64* rng) {
  torch::Tensor out = torch::empty({static_cast<int64_t>(refs.size()), 1, 32, 32});
  float* dst = out.data_ptr<float>();
  for (size_t i = 0; i < refs.size(); ++i) {
    const uint8_t* src = scenes[refs[i].scene].patches->patch(refs[i].patch);
    if (rng) {
      AugmentPatch(src, (*transforms)[i], aug, true, *rng, dst + i * 1024);
    } else {
      AugmentationOptions none;
      std::mt19937_64 unused;
      AugmentPatch(src, 0, none, false, unused, dst + i * 1024);
    }
  }
  return out;
}

}  // namespace geodesc
