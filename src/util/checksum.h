// FNV-1a 64-bit: a small checksum to detect truncated or damaged files.
#pragma once

#include <cstddef>
#include <cstdint>

namespace geodesc {

inline uint64_t Fnv1a64(const void* data, size_t size, uint64_t hash = 0xcbf29ce484222325ull) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < size; ++i) {
    hash ^= p[i];
    hash *= 0x100000001b3ull;
  }
  return hash;
}

}  // namespace geodesc
