// SIFT keypoints with the GeoDesc reference settings (reference §1): OpenCV
// SIFT, 3 layers per octave, contrast threshold 0.0067, edge threshold 10,
// sigma 1.6; a keypoint budget that keeps the largest keypoints (whole octaves
// first, as the reference selects by size), duplicates removed.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/types.hpp>
#include <string>

#include "features/keypoint.h"

namespace geodesc {

// Which keypoints a budget keeps: the largest (the GeoDesc reference, whole
// octaves first) or the strongest DoG responses (finer scales survive, which
// localise better; a row of the reconstruction study, docs/RESULTS.md "Reconstruction path").
enum class KeypointSelection { kLargestScale, kStrongestResponse };

struct SiftDetectorOptions {
  int max_keypoints = 8192;  // 0 keeps none; -1 keeps all (Check() refuses other negatives)
  KeypointSelection selection = KeypointSelection::kLargestScale;
  bool upright = false;      // orientation 0 for every keypoint
  int octave_layers = 3;
  // OpenCV's contrastThreshold, which it divides by octave_layers: 0.0067 is
  // the reference's (DoG peaks above 0.0022); 0.02 is COLMAP's peak_threshold
  // 0.02 / 3 = 0.0067 (its SiftExtractionOptions).
  double contrast_threshold = 0.0067;
  double edge_threshold = 10;
  double sigma = 1.6;
  // Images of more than this many megapixels are detected in tiles (0: never).
  // OpenCV SIFT keeps about eleven float copies of the 2x-upsampled image: ~1.5 GB
  // for 6 MP, ~6 GB for 24 MP. See DetectSiftKeypoints.
  double tile_above_megapixels = 12;
  int tile_size = 1024;  // side of a tile's own area, pixels
  void Check() const;
};

KeypointSelection ParseKeypointSelection(const std::string& name);  // "scale" | "response"
const char* KeypointSelectionName(KeypointSelection selection);

// Detects keypoints in an 8-bit grayscale image, sorted by scale, largest first.
//
// Tiled detection (images above tile_above_megapixels) bounds memory by the tile
// size. Keypoints with scale below sigma * D come from tiles of tile_size pixels,
// each detected with a margin of 16 D pixels around it and keeping the keypoints
// that fall in its own area; larger ones come from the whole image downscaled by
// D (the smallest power of two >= 2 that brings its long side to <= 2 tile_size),
// where they are the downscaled image's octaves >= 0 and fit in memory. The
// margin covers what SIFT looks at for the tiles' scales (its 5-pixel border and
// 4.5-sigma orientation window at the largest of them), so away from the
// image border the tiles find the keypoints the whole image does; the large
// scales are re-detected at lower resolution and agree less exactly.
Keypoints DetectSiftKeypoints(const cv::Mat& gray, const SiftDetectorOptions& options);

// Sorts by scale (largest first, ties by response) and removes duplicates:
// same (x, y, scale, orientation); when upright, same (x, y, scale).
void SortAndDeduplicate(Keypoints* keypoints, bool upright);

// Conversions to and from cv::KeyPoint (size = 2 sigma, angle in degrees). A
// keypoint without OpenCV octave information gets one derived from its scale,
// so that cv::SIFT::compute can describe it.
cv::KeyPoint ToCvKeyPoint(const Keypoint& kp, int octave_layers = 3);
Keypoint FromCvKeyPoint(const cv::KeyPoint& kp);
int SiftOctave(float scale, int octave_layers = 3);  // packed OpenCV octave word

}  // namespace geodesc
