// One worker's share of a job that many workers run at once (a Slurm array
// task, a Dask task): the items i of a sorted list with i % count == index.
// Every worker computes the same split from the same list, so no scheduler of
// ours hands out work, and a re-queued worker redoes exactly its own share.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace geodesc {

struct Shard {
  int index = 0;  // 0 .. count-1 (Slurm's SLURM_ARRAY_TASK_ID with --array=0-(N-1))
  int count = 1;

  bool whole() const { return count == 1; }
  std::string ToString() const { return std::to_string(index) + "/" + std::to_string(count); }
  void Check() const;
};

// "K/N" with 0 <= K < N; throws Error with a one-line message otherwise.
Shard ParseShard(const std::string& text);

// The indices of the shard's items among `n` (interleaved: sorted names from
// one camera or one scene spread over every worker).
std::vector<size_t> ShardIndices(size_t n, const Shard& shard);

}  // namespace geodesc
