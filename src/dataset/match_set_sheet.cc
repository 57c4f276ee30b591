#include "dataset/match_set_sheet.h"

#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace geodesc {

namespace {

cv::Mat PatchTile(const uint8_t* patch, int zoom) {
  cv::Mat p(32, 32, CV_8U, const_cast<uint8_t*>(patch)), big;
  cv::resize(p, big, cv::Size(32 * zoom, 32 * zoom), 0, 0, cv::INTER_NEAREST);
  return big;
}

}  // namespace

cv::Mat MatchSetSheet(const SceneDataset& scene, const std::vector<uint8_t>& pixels, std::mt19937_64& rng) {
  const int zoom = 2, tile = 32 * zoom, per_row = 6, rows = 8, label = 14;
  cv::Mat sheet(rows * (tile + label + 6) + 30, per_row * (2 * tile + 12), CV_8U, cv::Scalar(255));
  cv::putText(sheet, scene.name + ": sample match sets (one row per image pair), label = S_patch", {6, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0), 1, cv::LINE_AA);
  std::vector<size_t> usable;
  for (size_t i = 0; i < scene.pairs.size(); ++i)
    if (!scene.pairs[i].too_similar && scene.pairs[i].correspondences.size() >= per_row) usable.push_back(i);
  for (int r = 0; r < rows && !usable.empty(); ++r) {
    const ImagePairSet& pair = scene.pairs[usable[std::uniform_int_distribution<size_t>(0, usable.size() - 1)(rng)]];
    for (int c = 0; c < per_row; ++c) {
      const Correspondence& k =
          pair.correspondences[std::uniform_int_distribution<size_t>(0, pair.correspondences.size() - 1)(rng)];
      int x = c * (2 * tile + 12), y = 30 + r * (tile + label + 6);
      PatchTile(&pixels[size_t{k.patch_a} * 1024], zoom).copyTo(sheet(cv::Rect(x, y, tile, tile)));
      PatchTile(&pixels[size_t{k.patch_b} * 1024], zoom).copyTo(sheet(cv::Rect(x + tile + 2, y, tile, tile)));
      char text[32];
      std::snprintf(text, sizeof(text), "%.2f", k.s_patch);
      cv::putText(sheet, text, {x + tile - 14, y + tile + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0), 1,
                  cv::LINE_AA);
    }
  }
  return sheet;
}

}  // namespace geodesc
