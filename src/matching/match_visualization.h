// A side-by-side picture of two images with lines between matched keypoints,
// written as PNG. By default a readable subset: at most 150 inlier lines, spread
// over the first image and each in its own colour, with the counts in the
// caption. With `all_matches` every putative match is drawn, the inliers (green)
// on one pair of images and the outliers (magenta) on a second pair below it, so
// that neither hides the other.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "features/keypoint.h"
#include "matching/matcher.h"

namespace geodesc {

struct MatchDrawingOptions {
  int max_lines = 150;       // inlier lines in the subset picture (0: every inlier)
  bool all_matches = false;  // every match, outliers apart (max_lines unused)
  // The banner's first line (e.g. "geodesc: 861 inliers / 1234 putative");
  // what is drawn ("150 of 861 inliers drawn") is added after it.
  std::string caption;
  void Check() const;
};

// Images are 8-bit gray or BGR (drawn in colour where they are colour);
// `inlier` has one flag per match (shorter: the rest are outliers).
cv::Mat DrawMatches(const cv::Mat& image_a, const Keypoints& a, const cv::Mat& image_b, const Keypoints& b,
                    const std::vector<Match>& matches, const std::vector<bool>& inlier,
                    const MatchDrawingOptions& options);

// Up to `count` of the matches `candidates` (indices into `matches`), spread
// over an image of `size` by their first keypoints: a grid of about `count`
// cells, one match per cell in turn, in the order given (only the keypoints
// decide, so that a caller without distances draws the same picture).
std::vector<size_t> SpreadMatchSubset(const Keypoints& a, const std::vector<Match>& matches,
                                      const std::vector<size_t>& candidates, size_t count, cv::Size size);

// Writes any image atomically (PNG/JPEG by extension); throws Error on failure.
void WriteImageAtomic(const std::string& path, const cv::Mat& image);

}  // namespace geodesc
