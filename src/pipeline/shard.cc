#include "pipeline/shard.h"

#include <cstdlib>

#include "util/error.h"

namespace geodesc {

void Shard::Check() const {
  geodesc::Check(count >= 1 && index >= 0 && index < count,
                 "shard " + ToString() + ": want K/N with 0 <= K < N (e.g. 0/4 .. 3/4)");
}

Shard ParseShard(const std::string& text) {
  const size_t slash = text.find('/');
  auto number = [&](const std::string& s) {
    char* end = nullptr;
    long v = s.empty() ? -1 : std::strtol(s.c_str(), &end, 10);
    Check(!s.empty() && end && *end == '\0' && v >= 0 && v < (1 << 24),
          "shard '" + text + "': want K/N with 0 <= K < N (e.g. 0/4 .. 3/4)");
    return static_cast<int>(v);
  };
  Check(slash != std::string::npos, "shard '" + text + "': want K/N with 0 <= K < N (e.g. 0/4 .. 3/4)");
  Shard shard{number(text.substr(0, slash)), number(text.substr(slash + 1))};
  shard.Check();
  return shard;
}

std::vector<size_t> ShardIndices(size_t n, const Shard& shard) {
  shard.Check();
  std::vector<size_t> out;
  for (size_t i = static_cast<size_t>(shard.index); i < n; i += static_cast<size_t>(shard.count)) out.push_back(i);
  return out;
}

}  // namespace geodesc
