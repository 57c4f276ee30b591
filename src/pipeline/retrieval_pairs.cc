#include "pipeline/retrieval_pairs.h"

#include <cstdlib>

#include "features/feature_file.h"
#include "image/image_io.h"
#include "pipeline/feature_directory.h"
#include "pipeline/image_pairs.h"
#include "util/error.h"

namespace geodesc {

void PairSelectionOptions::Check() const {
  geodesc::Check(!features_dir.empty(), "no feature directory given");
  if (scheme.rfind("retrieval:", 0) == 0) {
    geodesc::Check(std::atoi(scheme.c_str() + 10) >= 1, "pairs: retrieval needs K >= 1 (e.g. retrieval:20)");
    geodesc::Check(!codebook.empty(), "pairs: retrieval needs a codebook (--codebook FILE.gdv)");
  } else {
    geodesc::Check(scheme == "exhaustive" || scheme.rfind("sequential:", 0) == 0,
                   "pairs: unknown scheme '" + scheme + "' (exhaustive, sequential:N or retrieval:K)");
  }
}

std::vector<std::pair<std::string, std::string>> SelectPairsFromFeatures(const PairSelectionOptions& options) {
  options.Check();
  const std::vector<std::string> names = FeatureDirectoryImages(options.features_dir);
  std::vector<std::pair<int, int>> pairs;
  if (options.scheme.rfind("retrieval:", 0) == 0) {
    const VladCodebook codebook = ReadVladCodebook(options.codebook);
    cv::Mat vectors(static_cast<int>(names.size()), codebook.centers.rows * codebook.centers.cols, CV_32F);
    for (size_t i = 0; i < names.size(); ++i) {
      const std::string path = FeatureFilePath(options.features_dir, names[i]);
      try {
        VladVector(codebook, ReadFeatureFile(path)).copyTo(vectors.row(static_cast<int>(i)));
      } catch (const Error& e) {
        throw Error(path + ": " + e.what());
      }
      if (options.progress) options.progress(i + 1, names.size());
    }
    pairs = RetrievalPairs(vectors, std::atoi(options.scheme.c_str() + 10));
  } else {
    pairs = SelectImagePairs(names, options.scheme);
  }
  std::vector<std::pair<std::string, std::string>> out;
  out.reserve(pairs.size());
  for (auto [i, j] : pairs) out.emplace_back(names[i], names[j]);
  return out;
}

void CodebookTrainingOptions::Check() const {
  extraction.Check();
  vlad.Check();
  geodesc::Check(!images.empty(), "no training images for the codebook");
  geodesc::Check(descriptors_per_image >= 1, "descriptors_per_image must be >= 1");
}

VladCodebook TrainCodebookOnImages(const CodebookTrainingOptions& options) {
  options.Check();
  ExtractionOptions extraction = options.extraction;
  extraction.detector.max_keypoints = options.descriptors_per_image;  // the strongest first
  extraction.quantize = false;
  FeatureExtractor extractor(extraction);
  cv::Mat samples;
  for (size_t i = 0; i < options.images.size(); ++i) {
    FeatureSet f = extractor.Extract(LoadGrayImage(options.images[i]));
    if (f.size() > 0) samples.push_back(FloatDescriptors(f));
    if (options.progress) options.progress(i + 1, options.images.size());
  }
  return TrainVladCodebook(samples, extraction.kind, extractor.model_id(), options.vlad);
}

}  // namespace geodesc
