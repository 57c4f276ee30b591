#include "describe/patch_describer.h"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "describe/dsp_sift.h"
#include "describe/feature_extractor.h"
#include "describe/quantize.h"
#include "features/descriptor_pca.h"
#include "describe/sift_descriptor.h"
#include "features/patch_sampler.h"
#include "network/tfeat.h"
#include "util/error.h"

namespace geodesc {

PatchDescriber::PatchDescriber(DescriptorKind kind, const std::string& model_path, const NetworkOptions& network,
                               bool quantize, bool normalize)
    : kind_(kind), quantize_(quantize) {
  Check(normalize || kind == DescriptorKind::kTfeat, "only TFeat descriptors can be left unnormalised");
  model_path_ = model_path.empty() ? DefaultModelPath() : model_path;
  if (kind == DescriptorKind::kGeoDesc) network_ = std::make_unique<DescriptorNetwork>(LoadModel(model_path_), network);
  if (kind == DescriptorKind::kTfeat) tfeat_ = std::make_unique<TfeatNetwork>(model_path, network, normalize);
}

PatchDescriber::~PatchDescriber() = default;

void PatchDescriber::UsePca(int dims, const std::string& pca_path) {
  Check(dims >= 0 && dims <= 128, "--dims must be in [0, 128] (0: the full descriptors)");
  Check(dims == 0 || network_, "--dims (PCA) applies to --descriptor geodesc only");
  dims_ = dims;
  pca_ = dims > 0 ? std::make_shared<const DescriptorPca>(LoadModelPca(pca_path, model_path_, network_->model()))
                  : nullptr;
}

namespace {

cv::Mat DescribeSift(const cv::Mat& column, DescriptorKind kind, double patch_sigmas) {
  const int side = column.cols, n = column.rows / side;
  cv::Mat out(n, 128, CV_32F, cv::Scalar(0));
  const float c = (side - 1) / 2.0f;
  const bool root = kind == DescriptorKind::kRootSift;
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
    for (int k = range.start; k < range.end; ++k) {
      if (kind == DescriptorKind::kDspSift) {
        DspSiftOfPatch(column.rowRange(k * side, (k + 1) * side), static_cast<float>(2.0 * side / patch_sigmas),
                       DspSiftOptions{}, out.row(k));
        continue;
      }
      // octave 0: the descriptor is computed on the (1.6-blurred) patch itself.
      std::vector<cv::KeyPoint> kp{cv::KeyPoint(c, c, static_cast<float>(2.0 * side / patch_sigmas), 0.0f, 0.0f, 0)};
      cv::Mat d;
      sift->compute(column.rowRange(k * side, (k + 1) * side), kp, d);
      Check(d.rows == 1, "SIFT dropped the centre keypoint of a patch");
      NormalizeSiftRow(d, root, out.row(k));
    }
  });
  return out;
}

}  // namespace

cv::Mat PatchDescriber::Describe(const cv::Mat& column) const {
  Check(!column.empty() && column.type() == CV_8UC1 && column.rows % column.cols == 0,
        "patch description needs 8-bit square patches stacked vertically");
  const int side = column.cols, n = column.rows / side;
  cv::Mat out;
  if (IsLearned(kind_)) {
    // Both networks take 32x32 patches: GeoDesc standardised, TFeat raw (its
    // instance norm standardises).
    constexpr int kSize = 32;
    const bool standardize = kind_ == DescriptorKind::kGeoDesc;
    std::vector<float> patches(static_cast<size_t>(n) * kSize * kSize);
    cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
      for (int k = range.start; k < range.end; ++k) {
        cv::Mat small, f(kSize, kSize, CV_32F, patches.data() + static_cast<size_t>(k) * kSize * kSize);
        cv::resize(column.rowRange(k * side, (k + 1) * side), small, cv::Size(kSize, kSize), 0, 0, cv::INTER_LINEAR);
        small.convertTo(f, CV_32F);
        BlurPatches(f.ptr<float>(), 1, kSize, input_blur_);
        if (standardize) StandardizePatch(f.ptr<float>(), static_cast<size_t>(kSize) * kSize);
      }
    });
    out.create(n, 128, CV_32F);
    if (tfeat_) {
      tfeat_->Describe(patches.data(), static_cast<size_t>(n), out.ptr<float>());
    } else {
      network_->Describe(patches.data(), static_cast<size_t>(n), out.ptr<float>());
    }
  } else if (input_blur_ > 0) {
    // The same blur at the patch's own resolution (sigma scaled from 32 pixels to `side`).
    cv::Mat f, blurred;
    column.convertTo(f, CV_32F);  // continuous: the patches lie one after another
    BlurPatches(f.ptr<float>(), static_cast<size_t>(n), side, input_blur_ * side / 32.0);
    f.convertTo(blurred, CV_8U);
    out = DescribeSift(blurred, kind_, sift_patch_sigmas_);
  } else {
    out = DescribeSift(column, kind_, sift_patch_sigmas_);
  }
  if (pca_) out = pca_->Project(out, dims_);
  return quantize_ ? QuantizeDescriptors(out) : out;
}

void BlurPatches(float* patches, size_t count, int size, double sigma) {
  if (sigma <= 0) return;
  for (size_t k = 0; k < count; ++k) {
    cv::Mat f(size, size, CV_32F, patches + k * static_cast<size_t>(size) * size);
    cv::GaussianBlur(f, f, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT_101);
  }
}

double ModelInputBlur(const ModelFile& model) {
  Check(model.window_k > 0 && model.level_blur > 0, "model: no window k or level blur recorded");
  return 32.0 * model.level_blur / model.window_k;
}

}  // namespace geodesc
