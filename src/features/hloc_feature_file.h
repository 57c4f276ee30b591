// Feature files in hloc's layout (features.h5 of the hierarchical localisation
// toolbox), so that GeoDesc features go straight into hloc's matchers and its
// COLMAP triangulation. One HDF5 group per image name (a name with '/' makes
// nested groups, as h5py does) holding:
//   keypoints    N x 2 float32  x, y; pixel centres at integer coordinates
//                               (OpenCV's and hloc's convention)
//   descriptors  D x N float32  transposed, as hloc stores them; uint8 features
//                               are de-quantised to unit float rows first
//   scores       N     float32  detector response
//   scales       N     float32  Gaussian sigma in pixels
//   oris         N     float32  orientation, radians
//   image_size   2     int32    width, height
// The file is written under a temporary name and renamed by Commit(), so a
// failed or interrupted export never leaves a partial file under its name.
#pragma once

#include <set>
#include <string>

#include "features/feature_set.h"
#include "util/hdf5_writer.h"

namespace geodesc {

class HlocFeatureWriter {
 public:
  explicit HlocFeatureWriter(const std::string& path) : file_(path) {}  // throws Error if it cannot create the file
  HlocFeatureWriter(const HlocFeatureWriter&) = delete;
  HlocFeatureWriter& operator=(const HlocFeatureWriter&) = delete;

  // Adds image `name` (e.g. "sub/img1.jpg"); a name given twice is an Error.
  void Add(const std::string& name, const FeatureSet& features);
  // Closes the file and renames it onto its path; throws Error on failure (a full disk).
  void Commit() { file_.Commit(); }

 private:
  Hdf5Writer file_;
  std::set<std::string> names_;
};

}  // namespace geodesc
