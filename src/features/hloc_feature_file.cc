#include "features/hloc_feature_file.h"

#include <vector>

#include "util/error.h"

namespace geodesc {

void HlocFeatureWriter::Add(const std::string& name, const FeatureSet& features) {
  const std::string& path = file_.path();
  Check(!name.empty() && name.front() != '/' && name.back() != '/', path + ": bad image name '" + name + "'");
  CheckFiniteDescriptors(features.descriptors, path + ": " + name);  // hloc's matchers would read NaN rows
  Check(names_.insert(name).second, path + ": image name '" + name + "' given twice");
  const uint64_t n = features.size();
  std::vector<float> xy(2 * n), scores(n), scales(n), oris(n);
  for (size_t i = 0; i < n; ++i) {
    const Keypoint& k = features.keypoints[i];
    xy[2 * i] = k.x;
    xy[2 * i + 1] = k.y;
    scores[i] = k.response;
    scales[i] = k.scale;
    oris[i] = k.orientation;
  }
  cv::Mat dt;  // D x N, contiguous
  uint64_t dim = features.descriptors.cols > 0 ? static_cast<uint64_t>(features.descriptors.cols) : 128;
  if (n > 0) {
    dt = FloatDescriptors(features).t();
    dim = static_cast<uint64_t>(dt.rows);
  }
  const int32_t size[2] = {features.image_width, features.image_height};
  using T = Hdf5Dataset::Type;
  file_.WriteGroup(name, {{"keypoints", {n, 2}, T::kFloat32, xy.data()},
                          {"descriptors", {dim, n}, T::kFloat32, n > 0 ? dt.ptr<float>() : nullptr},
                          {"scores", {n}, T::kFloat32, scores.data()},
                          {"scales", {n}, T::kFloat32, scales.data()},
                          {"oris", {n}, T::kFloat32, oris.data()},
                          {"image_size", {2}, T::kInt32, size}});
}

}  // namespace geodesc
