#include "util/hdf5_writer.h"

#include <hdf5.h>
#include <hdf5_hl.h>

#include <cstdio>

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

}  // namespace

Hdf5Writer::Hdf5Writer(const std::string& path) : path_(path), temp_path_(TempPathFor(path)) {
  SetUpHdf5();
  file_ = H5Fcreate(temp_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  Check(file_ >= 0, path + ": cannot create HDF5 file");
}

Hdf5Writer::~Hdf5Writer() {
  if (file_ >= 0) H5Fclose(file_);
  if (!committed_) std::remove(temp_path_.c_str());
}

void Hdf5Writer::WriteGroup(const std::string& name, const std::vector<Hdf5Dataset>& datasets) {
  Check(!committed_, path_ + ": already committed");
  const std::string where = path_ + " (" + name + ")";
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t group = H5Gcreate2(file_, name.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(lcpl);
  Check(group >= 0, where + ": cannot create group");
  static const float kNothing = 0;  // HDF5 wants a buffer even for zero elements
  bool written = true;
  std::string failed;
  for (const Hdf5Dataset& d : datasets) {
    std::vector<hsize_t> dims(d.dims.begin(), d.dims.end());
    hid_t type = d.type == Hdf5Dataset::Type::kInt32 ? H5T_NATIVE_INT32 : H5T_NATIVE_FLOAT;
    if (H5LTmake_dataset(group, d.name.c_str(), static_cast<int>(dims.size()), dims.data(), type,
                         d.data ? d.data : &kNothing) < 0) {
      written = false;
      failed = d.name;
      break;
    }
  }
  const herr_t closed = H5Gclose(group);
  Check(written, where + ": cannot write " + failed + " (disk full?)");
  Check(closed >= 0, where + ": cannot close group (disk full?)");
}

void Hdf5Writer::Commit() {
  Check(!committed_, path_ + ": already committed");
  const herr_t flushed = H5Fflush(file_, H5F_SCOPE_GLOBAL);
  const herr_t closed = H5Fclose(file_);
  file_ = -1;
  Check(flushed >= 0 && closed >= 0, path_ + ": write failed (disk full?)");
  CommitTempFile(temp_path_, path_);
  committed_ = true;
}

}  // namespace geodesc
