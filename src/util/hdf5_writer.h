// An HDF5 file written as a whole or not at all: datasets go into a temporary
// file, Commit() renames it onto its path, and a writer destroyed before
// Commit() removes it. The hloc feature and match files are built on it.
// HDF5's own error printing is switched off; failures are Errors.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace geodesc {

struct Hdf5Dataset {
  enum class Type { kFloat32, kInt32 };
  std::string name;                // within its group
  std::vector<uint64_t> dims;      // any may be 0
  Type type = Type::kFloat32;
  const void* data = nullptr;      // row-major, dims' product elements; may be null when empty
};

class Hdf5Writer {
 public:
  explicit Hdf5Writer(const std::string& path);  // throws Error if it cannot create the file
  ~Hdf5Writer();
  Hdf5Writer(const Hdf5Writer&) = delete;
  Hdf5Writer& operator=(const Hdf5Writer&) = delete;

  // Creates group `group` ("a/b" makes nested groups, as h5py does) holding
  // the datasets; throws Error if it exists already or a write fails.
  void WriteGroup(const std::string& group, const std::vector<Hdf5Dataset>& datasets);
  // Closes the file and renames it onto its path; throws Error on failure (a full disk).
  void Commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_, temp_path_;
  int64_t file_ = -1;  // hid_t
  bool committed_ = false;
};

}  // namespace geodesc
