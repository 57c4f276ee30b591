#include "features/hloc_feature_file.h"

#include <hdf5.h>
#include <hdf5_hl.h>

#include <cstdio>
#include <vector>

#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {
namespace {

// HDF5 prints an error stack to stderr on every failed call by default; the
// library reports errors as one-line Errors instead. And no atexit clean-up:
// after a failed write (a full disk) H5Fclose fails and leaves the file open,
// and HDF5 1.10's library shutdown then crashes closing it again (SIGSEGV in
// H5F__close_cb, found by BadInput.DiskFullDuringWrite). H5dont_atexit must
// come before any other HDF5 call.
void SetUpHdf5() {
  static const bool once = [] {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)once;
}

void MakeDataset(hid_t group, const char* name, std::vector<hsize_t> dims, hid_t type, const void* data,
                 const std::string& where) {
  static const float kNothing = 0;  // HDF5 wants a buffer even for zero elements
  Check(H5LTmake_dataset(group, name, static_cast<int>(dims.size()), dims.data(), type, data ? data : &kNothing) >= 0,
        where + ": cannot write " + name + " (disk full?)");
}

}  // namespace

HlocFeatureWriter::HlocFeatureWriter(const std::string& path) : path_(path), temp_path_(TempPathFor(path)) {
  SetUpHdf5();
  file_ = H5Fcreate(temp_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  Check(file_ >= 0, path + ": cannot create HDF5 file");
}

HlocFeatureWriter::~HlocFeatureWriter() {
  if (file_ >= 0) H5Fclose(file_);
  if (!committed_) std::remove(temp_path_.c_str());
}

void HlocFeatureWriter::Add(const std::string& name, const FeatureSet& features) {
  Check(!committed_, path_ + ": already committed");
  Check(!name.empty() && name.front() != '/' && name.back() != '/', path_ + ": bad image name '" + name + "'");
  Check(names_.insert(name).second, path_ + ": image name '" + name + "' given twice");
  const std::string where = path_ + " (" + name + ")";
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t group = H5Gcreate2(file_, name.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(lcpl);
  Check(group >= 0, where + ": cannot create group");
  try {
    const size_t n = features.size();
    std::vector<float> xy(2 * n), scores(n), scales(n), oris(n);
    for (size_t i = 0; i < n; ++i) {
      const Keypoint& k = features.keypoints[i];
      xy[2 * i] = k.x;
      xy[2 * i + 1] = k.y;
      scores[i] = k.response;
      scales[i] = k.scale;
      oris[i] = k.orientation;
    }
    MakeDataset(group, "keypoints", {n, 2}, H5T_NATIVE_FLOAT, xy.data(), where);
    if (n > 0) {
      const cv::Mat dt = FloatDescriptors(features).t();  // D x N, contiguous
      MakeDataset(group, "descriptors", {static_cast<hsize_t>(dt.rows), n}, H5T_NATIVE_FLOAT, dt.ptr<float>(), where);
    } else {
      const hsize_t dim = features.descriptors.cols > 0 ? features.descriptors.cols : 128;
      MakeDataset(group, "descriptors", {dim, 0}, H5T_NATIVE_FLOAT, nullptr, where);
    }
    MakeDataset(group, "scores", {n}, H5T_NATIVE_FLOAT, scores.data(), where);
    MakeDataset(group, "scales", {n}, H5T_NATIVE_FLOAT, scales.data(), where);
    MakeDataset(group, "oris", {n}, H5T_NATIVE_FLOAT, oris.data(), where);
    const int32_t size[2] = {features.image_width, features.image_height};
    MakeDataset(group, "image_size", {2}, H5T_NATIVE_INT32, size, where);
  } catch (...) {
    H5Gclose(group);
    throw;
  }
  Check(H5Gclose(group) >= 0, where + ": cannot close group (disk full?)");
}

void HlocFeatureWriter::Commit() {
  Check(!committed_, path_ + ": already committed");
  const herr_t flushed = H5Fflush(file_, H5F_SCOPE_GLOBAL);
  const herr_t closed = H5Fclose(file_);
  file_ = -1;
  Check(flushed >= 0 && closed >= 0, path_ + ": write failed (disk full?)");
  CommitTempFile(temp_path_, path_);
  committed_ = true;
}

}  // namespace geodesc
