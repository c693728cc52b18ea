#include "caoa/util/shard.h"

#include "caoa/util/check.h"
#include "caoa/util/string.h"

namespace caoa {

std::string Shard::ToString() const { return StrCat(index, "/", count); }

std::string Shard::FileName(const std::string& stem, const std::string& extension) const {
  return IsWhole() ? StrCat(stem, ".", extension)
                   : StrCat(stem, ".", index, "-of-", count, ".", extension);
}

Shard ParseShard(const std::string& text) {
  const std::vector<std::string> parts = Split(text, '/');
  CAOA_CHECK_INPUT(parts.size() == 2, "--shard", "expected i/N, got '" << text << "'");
  const auto index = ParseInt(Trim(parts[0]));
  const auto count = ParseInt(Trim(parts[1]));
  CAOA_CHECK_INPUT(index && count, "--shard", "expected integers i/N, got '" << text << "'");
  CAOA_CHECK_INPUT(*count >= 1 && *count <= 1000000, "--shard", "N must be in [1, 1e6]");
  CAOA_CHECK_INPUT(*index >= 0 && *index < *count, "--shard",
                   "i must be in [0, N), got '" << text << "'");
  Shard shard;
  shard.index = static_cast<int>(*index);
  shard.count = static_cast<int>(*count);
  return shard;
}

}  // namespace caoa
