// The .gdmatches file: the matches of a list of image pairs, as one shard of
// `geodesc match-pairs` writes them for `geodesc colmap-merge`. Little-endian
// (docs/FILE_FORMATS.md):
//
//   0     8   magic "GDMTCH\0\1"
//   8     4   u32 format version (1)
//   12    4   u32 number of pairs P
//   then P times:
//         4   u32 byte length L0, then L0 bytes: image name 0 (UTF-8)
//         4   u32 byte length L1, then L1 bytes: image name 1
//         4   u32 number of matches M, then M x (u32 a, u32 b, float32 distance)
//   end-8 8   u64 FNV-1a checksum of all preceding bytes
//
// Written whole or not at all (util/atomic_file.h).
#pragma once

#include <string>
#include <vector>

#include "matching/matcher.h"

namespace geodesc {

constexpr uint32_t kMatchFileVersion = 1;

struct PairMatches {
  std::string name0, name1;  // image names as in the pairs list
  std::vector<Match> matches;
};

void WriteMatchFile(const std::string& path, const std::vector<PairMatches>& pairs);  // atomic
std::vector<PairMatches> ReadMatchFile(const std::string& path);                      // throws Error
std::vector<PairMatches> ParseMatchFile(const uint8_t* data, size_t size, const std::string& name);

}  // namespace geodesc
