// A file of fixed-size embeddings keyed by a string naming a CAD model, so that library models
// are embedded once (SEM symmetry vectors, retrieval descriptors). `caoa align` keys them by
// "<synset>_<id>@<SHA-256 of the mesh file>" (pipeline/aligner.cc), so that a library whose ids
// name other meshes gets new embeddings; the trainers' SEM cache by the model key alone.
//
// File layout (little-endian): magic "CAOAEMB1", u32 dimension, u32 count, u32 tag length, tag
// bytes, then per entry u32 key length, key bytes, dimension x f32; finally u64 checksum (MixBits
// chain) of everything before it. The tag names the network that produced the vectors (its
// fingerprint), so a cache written by other weights is detected. Written atomically.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace caoa {

class EmbeddingCache {
 public:
  EmbeddingCache(int dimension, std::string tag);

  // Throws caoa::Error when the vector's size is not dimension() or a value is not finite.
  void Put(const std::string& key, const std::vector<float>& embedding);
  // Null when absent.
  const std::vector<float>* Find(const std::string& key) const;
  bool Contains(const std::string& key) const { return entries_.count(key) > 0; }
  size_t size() const { return entries_.size(); }
  int dimension() const { return dimension_; }
  const std::string& tag() const { return tag_; }
  const std::map<std::string, std::vector<float>>& entries() const { return entries_; }

  void Save(const std::string& path) const;
  // Throws InputError naming the file when it is missing, truncated or corrupt.
  static EmbeddingCache Load(const std::string& path);
  // The cache at `path` when it exists and was written with this `tag` and `dimension` (by the
  // same weights); otherwise an empty cache with them ("" path: always empty). A corrupt file
  // throws as Load does.
  static EmbeddingCache LoadIfMatching(const std::string& path, int dimension,
                                       const std::string& tag);

 private:
  int dimension_;
  std::string tag_;
  std::map<std::string, std::vector<float>> entries_;
};

}  // namespace caoa
