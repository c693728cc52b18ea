// The CAD pool index: what `caoa align` needs of every model of a CAD library, computed once by
// `caoa library index` and stored beside the library, so that a run with the 3,184-model real
// pool reads neither the meshes retrieval does not pick nor hashes them:
//
//   <library>/caoa_index/index.json               format version, model count, the fingerprints of
//                                                 the weights it was built with, point counts;
//                                                 written last (a half-built index has none)
//   <library>/caoa_index/mesh_files.json          per model: mesh file size, mtime (ns), SHA-256
//   <library>/caoa_index/points_<n>.bin           per model: the n surface samples of
//                                                 CadPool::SurfacePoints (same seed), read lazily
//                                                 per model through an offset table
//   <library>/caoa_index/retrieval_embeddings.bin the aligner's embedding caches
//   <library>/caoa_index/sem_embeddings.bin       (align/embedding_cache.h, tagged by weights)
//
// A model whose mesh file changed (size or mtime) since the index was built is hashed, sampled and
// embedded again at run time; weights other than the index's are detected by the caches' tags.
// Both are reported (a warning with the count and the command that rebuilds), never silent.
#pragma once

#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "caoa/geometry/types.h"

namespace caoa {

constexpr int kCadPoolIndexVersion = 1;
constexpr const char* kCadPoolIndexFolder = "caoa_index";

std::string CadPoolIndexDir(const std::string& library_root);  // <library>/caoa_index

struct IndexedMeshFile {
  uint64_t size = 0;
  int64_t mtime_ns = 0;
  std::string sha256;
};

// Size and modification time of a file (InputError naming it when it cannot be stat'ed).
IndexedMeshFile StatMeshFile(const std::string& path);

// The per-model surface points of one sample count: written whole, read one model at a time.
class IndexedPoints {
 public:
  // Opens `path` and reads its offset table; InputError naming it when malformed.
  explicit IndexedPoints(const std::string& path);
  int count() const { return count_; }
  bool Contains(const std::string& key) const { return offsets_.count(key) > 0; }
  // The model's points; InputError when the block is truncated or corrupt.
  Points Read(const std::string& key);
  // Writes `points` (each of exactly `count` points) atomically.
  static void Write(const std::string& path, int count,
                    const std::map<std::string, Points>& points);

 private:
  std::string path_;
  int count_ = 0;
  std::map<std::string, uint64_t> offsets_;
  std::ifstream in_;
};

// What index.json records.
struct CadPoolIndexInfo {
  int version = kCadPoolIndexVersion;
  int models = 0;
  std::vector<int> point_counts;
  std::string retrieval_tag, sem_tag;  // The embedding caches' tags (weights fingerprints).
  std::string created_utc;
  double build_seconds = 0.0;
};

// Reads <dir>/index.json and <dir>/mesh_files.json. Returns false when the index is absent;
// throws InputError naming the file when it is malformed or of another version.
bool ReadCadPoolIndex(const std::string& dir, CadPoolIndexInfo* info,
                      std::map<std::string, IndexedMeshFile>* mesh_files);
void WriteCadPoolIndexInfo(const std::string& dir, const CadPoolIndexInfo& info);
void WriteIndexedMeshFiles(const std::string& dir,
                           const std::map<std::string, IndexedMeshFile>& mesh_files);

struct CadPoolIndexOptions {
  std::string library;
  std::string models_dir;  // The weights whose embeddings are stored (the shipped ones).
  int num_threads = 0;     // LibTorch threads; 0 = all cores.
  void Check() const;      // Throws InputError.
};

struct CadPoolIndexReport {
  std::string index_dir;
  CadPoolIndexInfo info;
  int unreadable = 0;  // Models left out (their reasons are logged).
};

// Builds (or rebuilds) <library>/caoa_index with progress on stderr.
CadPoolIndexReport BuildCadPoolIndex(const CadPoolIndexOptions& options);

}  // namespace caoa
