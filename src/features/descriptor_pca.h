// Compact descriptors: a PCA of one model's descriptors,
// fitted on training-scene images only (`geodesc train-pca`), that projects
// 128-d descriptors onto their first `dims` principal directions (optionally
// whitened: each divided by the square root of its variance) and renormalises
// them to unit length, so that the matcher and uint8 quantisation work as for
// full descriptors.
//
// Stored beside the model as a side file (default: the model's path with
// ".pca" for ".gdm") that names the model's id: a projection is never applied
// to another model's descriptors.
//
//   offset  size  field
//   0       8     magic "GDPCA\x1a\0\0"
//   8       4     u32 format version (1)
//   12      4     u32 J, bytes of the JSON header
//   16      J     JSON: model_id, input_dim, whiten, samples, images, source, eigenvalues
//   ...           float32 mean (input_dim), then components (input_dim x input_dim, row-major,
//                 one principal direction per row, largest variance first)
//   end-8   8     u64 FNV-1a checksum of all preceding bytes
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace geodesc {

struct DescriptorPca {
  std::string model_id;              // the model whose descriptors it was fitted on
  int input_dim = 128;
  bool whiten = false;
  cv::Mat mean;                      // 1 x input_dim CV_32F
  cv::Mat components;                // input_dim x input_dim CV_32F, rows: directions
  std::vector<double> eigenvalues;   // input_dim, descending
  size_t samples = 0, images = 0;    // what it was fitted on
  std::string source;                // free text: the folders

  // N x dims CV_32F unit rows (zero rows stay zero). `descriptors`: N x
  // input_dim CV_32F. dims in [1, input_dim].
  cv::Mat Project(const cv::Mat& descriptors, int dims) const;
};

// PCA of the rows of `descriptors` (N x D CV_32F, N > D).
DescriptorPca FitDescriptorPca(const cv::Mat& descriptors, bool whiten);

// Atomic write; read throws Error naming the file (missing, truncated, damaged).
void WriteDescriptorPca(const std::string& path, const DescriptorPca& pca);
DescriptorPca ReadDescriptorPca(const std::string& path);

// "models/geodesc.gdm" -> "models/geodesc.pca".
std::string DefaultPcaPath(const std::string& model_path);

}  // namespace geodesc
