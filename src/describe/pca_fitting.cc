#include "describe/pca_fitting.h"

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <random>
#include <set>

#include "evaluation/synthetic_pairs.h"
#include "image/image_io.h"
#include "util/error.h"

namespace geodesc {

void PcaFitOptions::Check() const {
  extraction.Check();
  geodesc::Check(extraction.kind == DescriptorKind::kGeoDesc, "PCA: fitted for GeoDesc descriptors only");
  geodesc::Check(extraction.dims == 0, "PCA: is fitted on the full descriptors (dims 0)");
  geodesc::Check(!extraction.quantize, "PCA: is fitted on float descriptors");
  geodesc::Check(per_image >= 1, "PCA: descriptors per image must be positive");
  geodesc::Check(max_side == 0 || max_side >= 64, "PCA: --max-side must be 0 or at least 64");
}

DescriptorPca FitPcaOnImages(const std::vector<std::string>& images, const PcaFitOptions& options,
                             const ProgressCallback& progress) {
  options.Check();
  Check(!images.empty(), "PCA: no images given");
  FeatureExtractor extractor(options.extraction);
  std::mt19937_64 rng(options.seed);
  std::vector<cv::Mat> kept;
  size_t total = 0;
  std::set<std::string> folders;
  for (size_t i = 0; i < images.size(); ++i) {
    const FeatureSet f = extractor.Extract(LimitImageSide(LoadGrayImage(images[i]), options.max_side));
    std::vector<int> idx(f.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::shuffle(idx.begin(), idx.end(), rng);
    idx.resize(std::min(idx.size(), static_cast<size_t>(options.per_image)));
    cv::Mat rows(static_cast<int>(idx.size()), f.descriptors.cols, CV_32F);
    for (size_t k = 0; k < idx.size(); ++k) f.descriptors.row(idx[k]).copyTo(rows.row(static_cast<int>(k)));
    total += idx.size();
    kept.push_back(rows);
    folders.insert(std::filesystem::path(images[i]).parent_path().lexically_normal().string());
    if (progress) progress(i + 1, images.size());
  }
  cv::Mat all;
  cv::vconcat(kept, all);
  DescriptorPca pca = FitDescriptorPca(all, options.whiten);
  pca.model_id = extractor.network()->model().id;
  pca.images = images.size();
  for (const std::string& f : folders) pca.source += (pca.source.empty() ? "" : " ") + f;
  (void)total;
  return pca;
}

}  // namespace geodesc
