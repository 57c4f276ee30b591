#include "util/shipped_files.h"

#include <unistd.h>

#include <filesystem>

namespace geodesc {

namespace fs = std::filesystem;

std::vector<std::string> ShippedFileCandidates(const std::string& relative) {
  std::vector<std::string> candidates;
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n > 0) {
    exe[n] = 0;
    candidates.push_back((fs::path(exe).parent_path().parent_path() / "share/geodesc" / relative).string());
  }
#ifdef GEODESC_SOURCE_DIR
  candidates.push_back((fs::path(GEODESC_SOURCE_DIR) / relative).string());
#endif
  return candidates;
}

std::string FindShippedFile(const std::string& relative) {
  std::error_code ec;
  for (const std::string& c : ShippedFileCandidates(relative))
    if (fs::is_regular_file(c, ec)) return c;
  return "";
}

}  // namespace geodesc
