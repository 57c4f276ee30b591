#include "support/tiny_scene.h"

#include <random>

#include "dataset/scene_dataset.h"
#include "support/test_images.h"

namespace geodesc::testing {

void WriteTinyScene(const std::string& dir, const std::string& name, int tracks, int images, uint64_t seed) {
  std::mt19937_64 rng(seed);
  SceneDataset scene;
  scene.name = name;
  scene.window_k = 12.0;
  for (int i = 0; i < images; ++i) scene.images.push_back("img" + std::to_string(i) + ".png");
  cv::Mat texture = TexturedImage(64 * tracks, 64, seed);
  std::vector<uint8_t> pixels;
  std::vector<std::vector<uint32_t>> patch(tracks, std::vector<uint32_t>(images));
  for (int t = 0; t < tracks; ++t) {
    for (int i = 0; i < images; ++i) {
      int dx = static_cast<int>(rng() % 5), dy = static_cast<int>(rng() % 5);
      cv::Mat crop = texture(cv::Rect(64 * t + 16 + dx, 16 + dy, 32, 32)).clone();
      patch[t][i] = static_cast<uint32_t>(scene.records.size());
      scene.records.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(t), 1, 1, 2, 0});
      for (int r = 0; r < 32; ++r)
        for (int c = 0; c < 32; ++c) pixels.push_back(crop.at<uint8_t>(r, c));
    }
  }
  for (int i = 0; i < images; ++i) {
    for (int j = i + 1; j < images; ++j) {
      ImagePairSet pair{static_cast<uint32_t>(i), static_cast<uint32_t>(j), 0.5f, false, {}};
      for (int t = 0; t < tracks; ++t) pair.correspondences.push_back({patch[t][i], patch[t][j], 0.1f * (t % 10)});
      scene.pairs.push_back(pair);
    }
  }
  WriteSceneDataset(dir, scene, pixels);
}

}  // namespace geodesc::testing
