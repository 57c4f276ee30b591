// The network input for a list of patch references: the stored patches,
// standardised, augmented when an rng is given (a pair's two patches share
// their geometric transform, see training/augmentation.h).
#pragma once

#include <torch/torch.h>

#include <random>
#include <vector>

#include "dataset/scene_dataset.h"
#include "training/augmentation.h"
#include "training/batch_sampler.h"

namespace geodesc {

// [refs.size(), 1, 32, 32] floats. With `rng`, patch i gets geometric
// transform (*transforms)[i] and photometric changes drawn from `rng`;
// without, the plain standardised patches (validation, benchmarks).
torch::Tensor GatherPatches(const std::vector<SceneDataset>& scenes, const std::vector<PatchRef>& refs,
                            const std::vector<int>* transforms, const AugmentationOptions& aug, std::mt19937_64* rng);

}  // namespace geodesc
