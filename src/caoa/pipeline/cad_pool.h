// A CAD library opened lazily: the index is listed once, meshes are read and sampled only for the
// models a scan needs, and unreadable models are remembered (and reported) instead of aborting
// the scan. When the library has a pool index (<root>/caoa_index, cad_pool_index.h), mesh hashes
// and surface samples of the models whose files are unchanged come from it, without reading
// their meshes.
#pragma once

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "caoa/geometry/types.h"
#include "caoa/io/cad_library.h"
#include "caoa/pipeline/cad_pool_index.h"

namespace caoa {

class CadPool {
 public:
  // Lists the library (ListCadLibrary). Throws InputError when `root` has no models.
  explicit CadPool(const std::string& root);

  const std::string& root() const { return root_; }
  size_t size() const { return entries_.size(); }
  bool Contains(const std::string& key) const { return entries_.count(key) > 0; }
  const CadLibraryEntry& Entry(const std::string& key) const;  // Throws caoa::Error if absent.

  // Keys of the models whose synset is in `synsets` ("*" = every model), sorted.
  std::vector<std::string> KeysOfSynsets(const std::vector<std::string>& synsets) const;

  // The model (mesh and box), read on first use. Null when its file cannot be read; the reason
  // is then in failures().
  const CadModel* Model(const std::string& key);
  // `count` surface samples of the model in its CAD frame (deterministic in the key), or null.
  const Points* SurfacePoints(const std::string& key, int count);

  // SHA-256 of the model's mesh file (read once per pool), "" when it cannot be read: library
  // embeddings are cached under it, so that a library whose ids now name other meshes does not
  // reuse the embeddings of the old ones.
  const std::string& MeshHash(const std::string& key);

  // Model key -> why it could not be used (missing or malformed file, no surface).
  const std::map<std::string, std::string>& failures() const { return failures_; }

  // Drops the model's mesh (read again on next use); its samples and hash stay.
  void ReleaseModel(const std::string& key) { models_.erase(key); }

  // The pool index, null when the library has none (or an unreadable one: warned).
  const CadPoolIndexInfo* index_info() const { return index_info_.get(); }
  // Indexed models whose mesh file changed since the index was built (re-hashed when used).
  int stale_index_entries() const { return stale_index_entries_; }

 private:
  std::string root_;
  std::map<std::string, CadLibraryEntry> entries_;
  std::map<std::string, std::unique_ptr<CadModel>> models_;
  std::map<std::pair<std::string, int>, Points> samples_;
  std::map<std::string, std::string> failures_;
  std::map<std::string, std::string> mesh_hashes_;
  // The pool index: its info, the models whose indexed hash is current, the points files by count.
  std::unique_ptr<CadPoolIndexInfo> index_info_;
  std::set<std::string> indexed_current_;
  std::map<int, std::unique_ptr<IndexedPoints>> indexed_points_;
  int stale_index_entries_ = 0;
  void OpenIndex();
};

}  // namespace caoa
