// Shared by the fuzz targets: a scratch directory per process, writing the
// input to files for readers that take paths, and re-sealing checksums so
// that mutated inputs reach the parser behind the checksum test.
//
// The library's contract is that bad input throws geodesc::Error and nothing
// else: the targets catch only Error, so any other exception, crash,
// sanitizer report, leak or hang is a finding.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "util/checksum.h"
#include "util/error.h"

namespace geodesc::fuzz {

// A directory for this fuzzing process, removed at exit.
inline const std::string& ScratchDir() {
  static const std::string dir = [] {
    std::string base = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    if (const char* t = std::getenv("GEODESC_FUZZ_TMP")) base = t;
    std::string templ = base + "/geodesc-fuzz-XXXXXX";
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data())) std::abort();
    std::string d(buf.data());
    static std::string to_remove = d;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(to_remove, ec);
    });
    return d;
  }();
  return dir;
}

inline void WriteBytes(const std::string& path, const uint8_t* data, size_t size) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

// The input with its last 8 bytes replaced by the FNV-1a of the rest (the
// trailer of model, feature and scene-index files); empty if too short.
inline std::vector<uint8_t> WithTrailingChecksum(const uint8_t* data, size_t size) {
  if (size < 8) return {};
  std::vector<uint8_t> v(data, data + size);
  const uint64_t sum = Fnv1a64(v.data(), size - 8);
  std::memcpy(v.data() + size - 8, &sum, 8);
  return v;
}

// Splits the input at kPartSeparator into exactly n parts (missing parts are
// empty), for readers that take several files.
constexpr char kPartSeparator[] = "\n--geodesc-fuzz-part--\n";
inline std::vector<std::string> SplitParts(const uint8_t* data, size_t size, size_t n) {
  std::string all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  size_t start = 0;
  const size_t sep = std::strlen(kPartSeparator);
  while (parts.size() + 1 < n) {
    size_t at = all.find(kPartSeparator, start);
    if (at == std::string::npos) break;
    parts.push_back(all.substr(start, at - start));
    start = at + sep;
  }
  parts.push_back(all.substr(start));
  parts.resize(n);
  return parts;
}

// Runs `parse(data, size)` on the input as it is and once more with its
// checksum trailer re-sealed, so that mutations reach past the checksum test;
// geodesc::Error is the expected outcome of bad input and is swallowed.
template <typename Parse>
int ParseAsIsAndSealed(const uint8_t* data, size_t size, Parse&& parse) {
  auto run = [&](const uint8_t* d, size_t n) {
    try {
      parse(d, n);
    } catch (const Error&) {
    }
  };
  run(data, size);
  std::vector<uint8_t> sealed = WithTrailingChecksum(data, size);
  if (!sealed.empty()) run(sealed.data(), sealed.size());
  return 0;
}

}  // namespace geodesc::fuzz
