// Image retrieval for pair selection in large collections: VLAD (Jégou et
// al., CVPR 2010) aggregates an image's local descriptors into one global
// vector, the sums of residuals to the nearest of K codebook centres, with
// power (signed square root) and intra normalisation (Arandjelović and
// Zisserman, CVPR 2013), then L2. Images whose vectors are close are likely
// to overlap, so each image is matched only with its top k instead of all.
// The codebook is trained on training-scene descriptors only, and pinned to
// the descriptor and model that made them.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "features/feature_set.h"

namespace geodesc {

struct VladCodebook {
  cv::Mat centers;  // K x D float32
  DescriptorKind kind = DescriptorKind::kGeoDesc;
  std::string model_id;  // FeatureSet::model_id of the descriptors it was trained on
  int clusters() const { return centers.rows; }
};

struct VladTrainingOptions {
  int clusters = 64;
  int iterations = 25;    // k-means iterations (OpenCV's kmeans, k-means++ seeding)
  int attempts = 1;
  uint64_t seed = 1;
  void Check() const;
};

// `samples`: float descriptor rows of the training images (N x D, N >= clusters).
VladCodebook TrainVladCodebook(const cv::Mat& samples, DescriptorKind kind, const std::string& model_id,
                               const VladTrainingOptions& options);

// The .gdv codebook file (docs/FILE_FORMATS.md): magic "GDVLAD\0\1", u32
// version, u32 kind, u32 K, u32 D, 64-byte model id, K x D float32, u64 FNV-1a.
void WriteVladCodebook(const std::string& path, const VladCodebook& codebook);  // atomic
VladCodebook ReadVladCodebook(const std::string& path);
VladCodebook ParseVladCodebook(const uint8_t* data, size_t size, const std::string& name);

// 1 x (K * D) float32, unit norm (zero for an image without descriptors).
// Throws Error if the features were made by another descriptor or model.
cv::Mat VladVector(const VladCodebook& codebook, const FeatureSet& features);

// Each image paired with its `k` most similar others (by VLAD dot product),
// as index pairs i < j without repeats, in ascending order. `vectors` is
// N x (K * D), one row per image.
std::vector<std::pair<int, int>> RetrievalPairs(const cv::Mat& vectors, int k);

}  // namespace geodesc
