// A fresh temporary directory that is deleted with everything in it when the
// object goes out of scope (set GEODESC_KEEP_TEST_DIRS=1 to keep it for
// debugging).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/test_images.h"
#include "util/error.h"

namespace geodesc::testing {

class ScopedTempDir {
 public:
  explicit ScopedTempDir(const std::string& prefix = "geodesc_test_") : path_(MakeTempDir(prefix)) {
    Check(!path_.empty(), "cannot create a temporary directory");
  }
  ~ScopedTempDir() {
    if (std::getenv("GEODESC_KEEP_TEST_DIRS")) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::string& path() const { return path_; }
  // path() / name
  std::string operator/(const std::string& name) const {
    return (std::filesystem::path(path_) / name).string();
  }

 private:
  std::string path_;
};

}  // namespace geodesc::testing
