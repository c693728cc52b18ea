// `--shard i/N`: split a batch job over N independent processes (i is 0-based, 0 <= i < N).
// Item k belongs to shard k mod N, so shards are balanced and need no coordination.
#pragma once

#include <cstddef>
#include <string>

namespace caoa {

struct Shard {
  int index = 0;  // 0-based shard index.
  int count = 1;  // Total number of shards.

  bool Owns(size_t item) const { return static_cast<int>(item % count) == index; }
  bool IsWhole() const { return count == 1; }
  std::string ToString() const;  // "i/N"
  // A file that each shard writes for itself: "<stem>.<extension>" for the whole job,
  // "<stem>.<i>-of-<N>.<extension>" for shard i of N.
  std::string FileName(const std::string& stem, const std::string& extension) const;
};

// Parses "i/N"; throws InputError naming the option on malformed text or i >= N.
Shard ParseShard(const std::string& text);

}  // namespace caoa
