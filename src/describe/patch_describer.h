// Descriptors of ready-cut patches (HPatches' 65x65 patches):
//  * GeoDesc: each patch resized to 32x32 (cv::INTER_LINEAR, i.e. bilinear as
//    cv2.resize in the reference's HPatches script), standardised as at
//    extraction ((p - mean) / (std + 1e-8)), described by the network.
//  * TFeat: resized the same way, raw values (its instance norm standardises).
//  * SIFT / RootSIFT: OpenCV's SIFT descriptor of one upright keypoint at the
//    patch centre (pixel 32, 32) with KeyPoint::size = 65 / 5.303, octave 0,
//    as hpatches-benchmark's extract_opencv_sift.py: the 4x4-cell descriptor
//    window then spans the patch. RootSIFT: L1-normalised, square-rooted.
//  * DSP-SIFT: the same keypoint, SIFT pooled over window sizes (describe/dsp_sift.h).
//    Patches cut with another window (the prepared training scenes: k sigma)
//    set the span with SetSiftPatchSpan(k).
// All descriptors come back unit-norm CV_32F (TFeat: optionally raw), or uint8
// with `quantize`.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "features/feature_set.h"
#include "network/descriptor_network.h"

namespace geodesc {

class TfeatNetwork;
struct DescriptorPca;

class PatchDescriber {
 public:
  // `model_path`: GeoDesc's model (empty: the shipped one) or TFeat's weights
  // (empty: DefaultTfeatWeightsPath()); unused for SIFT.
  // `normalize` false (TFeat only): the network's outputs as they are.
  PatchDescriber(DescriptorKind kind, const std::string& model_path, const NetworkOptions& network, bool quantize,
                 bool normalize = true);
  ~PatchDescriber();

  // `column`: square patches of side column.cols stacked vertically (CV_8U).
  // Returns one row per patch: CV_32F unit rows, or CV_8U when quantising.
  cv::Mat Describe(const cv::Mat& column) const;

  // The patch side in units of the keypoint sigma (OpenCV KeyPoint::size / 2)
  // that SIFT assumes: 10.606 (HPatches, the default) or a scene's window k.
  void SetSiftPatchSpan(double sigmas) { sift_patch_sigmas_ = sigmas; }

  // A Gaussian blur of this sigma (pixels of the 32x32 input; learned
  // descriptors: after the resize, SIFT: on the patch, the sigma scaled to its
  // side), so that ready-cut sharp patches look as blurred as the patches a
  // model was trained on (ModelInputBlur), or as a control; 0: none.
  void SetInputBlur(double sigma) { input_blur_ = sigma; }

  // GeoDesc: project onto `dims` PCA directions (ExtractionOptions::dims,
  // pca_path), before any quantisation.
  void UsePca(int dims, const std::string& pca_path);

  const DescriptorNetwork* network() const { return network_.get(); }

 private:
  DescriptorKind kind_;
  bool quantize_;
  double sift_patch_sigmas_ = 10.606;
  double input_blur_ = 0;
  std::unique_ptr<DescriptorNetwork> network_;
  std::unique_ptr<TfeatNetwork> tfeat_;
  std::string model_path_;
  int dims_ = 0;
  std::shared_ptr<const DescriptorPca> pca_;
};

// The blur of a model's training patches in pixels of its 32x32 input: the
// scale-space level's blur (level_blur x sigma) over the window's k x sigma
// image pixels per 32 patch pixels, i.e. 32 level_blur / k (1.51 at k = 21.2).
double ModelInputBlur(const ModelFile& model);

// A Gaussian blur of `sigma` pixels on each of `count` float patches of
// side `size` stored one after another (PatchDescriber::SetInputBlur, the
// Python describe_patches(input_blur=True)); nothing where sigma is 0.
void BlurPatches(float* patches, size_t count, int size, double sigma);

}  // namespace geodesc
