#include "caoa/align/embedding_cache.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "caoa/util/binary_io.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {

namespace {

constexpr char kMagic[8] = {'C', 'A', 'O', 'A', 'E', 'M', 'B', '1'};

}  // namespace

EmbeddingCache::EmbeddingCache(int dimension, std::string tag)
    : dimension_(dimension), tag_(std::move(tag)) {
  CAOA_CHECK_GT(dimension, 0);
}

void EmbeddingCache::Put(const std::string& key, const std::vector<float>& embedding) {
  CAOA_CHECK_EQ(embedding.size(), static_cast<size_t>(dimension_));
  for (float value : embedding) CAOA_CHECK(std::isfinite(value)) << "non-finite embedding";
  entries_[key] = embedding;
}

const std::vector<float>* EmbeddingCache::Find(const std::string& key) const {
  const auto it = entries_.find(key);
  return it == entries_.end() ? nullptr : &it->second;
}

void EmbeddingCache::Save(const std::string& path) const {
  ByteWriter out;
  out.PutBytes(kMagic, sizeof(kMagic));
  out.Put<uint32_t>(static_cast<uint32_t>(dimension_));
  out.Put<uint32_t>(static_cast<uint32_t>(entries_.size()));
  out.PutString(tag_);
  for (const auto& [key, embedding] : entries_) {
    out.PutString(key);
    out.PutArray(embedding);
  }
  out.Put<uint64_t>(MixedWordChecksum(out.bytes().data(), out.bytes().size()));
  WriteFileAtomic(path, out.bytes());
}

EmbeddingCache EmbeddingCache::Load(const std::string& path) {
  const std::string bytes = ReadFileToString(path);
  CAOA_CHECK_INPUT(
      bytes.size() >= sizeof(kMagic) + 8 && std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) == 0,
      path, "not an embedding cache (bad magic)");
  uint64_t stored_checksum = 0;
  std::memcpy(&stored_checksum, bytes.data() + bytes.size() - 8, 8);
  CAOA_CHECK_INPUT(stored_checksum == MixedWordChecksum(bytes.data(), bytes.size() - 8), path,
                   "embedding cache checksum mismatch");
  ByteReader in(bytes.data(), bytes.size() - 8, path, "embedding cache");
  char magic[sizeof(kMagic)];
  in.GetBytes(magic, sizeof(magic));
  const uint32_t dimension = in.Get<uint32_t>();
  const uint32_t count = in.Get<uint32_t>();
  CAOA_CHECK_INPUT(dimension > 0 && dimension < (1u << 20), path, "bad dimension " << dimension);
  EmbeddingCache cache(static_cast<int>(dimension), in.GetString());
  for (uint32_t i = 0; i < count; ++i) {
    const std::string key = in.GetString();
    cache.entries_[key] = in.GetArray<float>(dimension);
  }
  CAOA_CHECK_INPUT(in.remaining() == 0, path, "trailing bytes in embedding cache");
  return cache;
}

EmbeddingCache EmbeddingCache::LoadIfMatching(const std::string& path, int dimension,
                                              const std::string& tag) {
  if (!path.empty() && FileExists(path)) {
    EmbeddingCache stored = Load(path);
    if (stored.tag() == tag && stored.dimension() == dimension) return stored;
  }
  return EmbeddingCache(dimension, tag);
}

}  // namespace caoa
