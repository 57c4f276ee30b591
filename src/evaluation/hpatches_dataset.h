// The HPatches patch release format (Balntas et al., CVPR 2017): one folder per
// sequence, 16 grayscale PNGs (ref, e1..e5, h1..h5, t1..t5), each a column of
// 65x65 patches stacked vertically; patch k of every file is the same physical
// point. Sequence names start with i_ (illumination change) or v_ (viewpoint).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace geodesc {

constexpr int kHPatchesPatchSize = 65;
constexpr int kHPatchesImageCount = 16;

// "ref", "e1".."e5", "h1".."h5", "t1".."t5": the official order.
const std::vector<std::string>& HPatchesImageTypes();
// Index into HPatchesImageTypes() of level 'e'|'h'|'t' and target 1..5 (0: ref).
int HPatchesImageIndex(char level, int target);

struct HPatchesSequence {
  std::string name;
  std::vector<cv::Mat> images;  // kHPatchesImageCount, each (65 N) x 65 CV_8U

  size_t size() const { return images.empty() ? 0 : static_cast<size_t>(images[0].rows / kHPatchesPatchSize); }
  // Patch k of image `type` (a view, not a copy).
  cv::Mat Patch(int type, size_t k) const;
  bool illumination() const { return name.rfind("i_", 0) == 0; }
};

// The sequence folders (those holding ref.png) directly inside `root`, sorted.
// Throws Error if `root` is not a directory or holds none.
std::vector<std::string> ListHPatchesSequences(const std::string& root);

// Reads one sequence folder; throws Error naming the file for a missing file,
// an unreadable image, a width other than 65, a height that is not a multiple
// of 65 or that differs between the files.
HPatchesSequence ReadHPatchesSequence(const std::string& dir);

// Writes the 16 files (each atomically) into `dir`, created if needed.
void WriteHPatchesSequence(const std::string& dir, const HPatchesSequence& sequence);

// The test sequences of an official split among `available`: full, illum
// (i_*), view (v_*), or a/b/c (the official 40 test sequences of each).
// Throws Error for an unknown split or one with no sequence in `available`.
std::vector<std::string> HPatchesSplit(const std::string& split, const std::vector<std::string>& available);

}  // namespace geodesc
