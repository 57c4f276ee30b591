// Builds an HPatches-format patch set from image sequences with ground-truth
// homographies (here the Oxford sequences: img1..img6, H1to<N>p), following
// the HPatches recipe (Balntas et al., CVPR 2017): regions detected on the
// reference image (DoG, Hessian, Harris; hpatches_regions.h), measurement
// region 5x the detected scale, 65x65 patches; for each target image the
// region is perturbed by a random affine jitter (rotation, anisotropic scale,
// translation) of easy / hard / tough magnitude, then mapped through the
// homography (its local affine approximation at the region centre) and
// resampled. Regions that leave any image are dropped. Patches are upright
// unless `oriented` is set.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "evaluation/hpatches_dataset.h"
#include "util/progress.h"

namespace geodesc {

// Uniform draws in [-x, x]: rotation (degrees), log2 of each axis' scale,
// translation of the centre in units of the region's half-width.
struct HPatchesJitter {
  double rotation_deg = 0, log2_scale = 0, translation = 0;
};

struct HPatchesMakerOptions {
  size_t max_patches = 4000;     // per sequence
  double region_factor = 5.0;    // region half-width (patch half-width 32 px) = 5 x detected sigma
  double min_scale = 2.0;        // smaller detections (sigma, px) are skipped
  size_t max_per_detector = 20000;
  // Median region overlaps (IoU) ~0.85 / 0.73 / 0.61: HPatches reports ~0.85 (easy) and ~0.72 (hard).
  HPatchesJitter easy{10, 0.22, 0.11}, hard{20, 0.42, 0.22}, tough{30, 0.65, 0.35};
  uint64_t seed = 42;
  // false: upright patches (the region's frame is axis-aligned in the reference
  // image); true: each region turned to its dominant gradient orientation
  // (patch_orientation.h), as the HPatches release cuts them; the targets follow
  // through the homography and the jitter either way.
  bool oriented = false;
  void Check() const;
};

struct HPatchesMakerStats {
  std::string name, source;
  size_t candidates[3] = {0, 0, 0};  // per detector (dog, hessian, harris)
  size_t kept[3] = {0, 0, 0};
  size_t patches = 0;
  double median_overlap[3] = {0, 0, 0};  // e, h, t: region IoU of jittered vs true frame
};

// images[0] is the reference, images[1..5] the targets (CV_8U); homographies[i]
// maps reference pixels to images[i + 1]. Throws Error if no region survives.
HPatchesSequence MakeHPatchesSequence(const std::string& name, const std::vector<cv::Mat>& images,
                                      const std::vector<cv::Mat>& homographies, const HPatchesMakerOptions& options,
                                      HPatchesMakerStats* stats = nullptr);

// The HPatches-style name of a source sequence: i_<name> for an illumination
// (exposure) change (leuven), v_<name> otherwise; graf becomes v_graffiti as
// in the release.
std::string HPatchesSequenceName(const std::string& source);

// Every sub-folder of `sequences_dir` with img1..img6 and H1to2p..H1to6p (.xml
// or the plain-text Oxford layout) becomes <out_root>/<HPatches name>/;
// also writes <out_root>/hpatches-make.json (parameters and statistics).
std::vector<HPatchesMakerStats> MakeHPatchesFromSequences(const std::string& sequences_dir,
                                                          const std::string& out_root,
                                                          const HPatchesMakerOptions& options,
                                                          const ProgressCallback& progress = nullptr);

// Whether the set at `root` was cut with `oriented`, from its hpatches-make.json;
// nullopt where there is none (the HPatches release, whose patches are oriented).
std::optional<bool> HPatchesSetOriented(const std::string& root);

}  // namespace geodesc
