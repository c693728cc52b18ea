#include "caoa/pipeline/cad_pool.h"

#include "caoa/align/point_prep.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/random.h"
#include "caoa/util/sha256.h"

namespace caoa {

CadPool::CadPool(const std::string& root) : root_(root) {
  for (CadLibraryEntry& entry : ListCadLibrary(root)) {
    const std::string key = entry.Key();
    entries_.emplace(key, std::move(entry));
  }
  CAOA_CHECK_INPUT(!entries_.empty(), root, "no CAD models in the library");
  OpenIndex();
}

void CadPool::OpenIndex() {
  const std::string dir = CadPoolIndexDir(root_);
  auto info = std::make_unique<CadPoolIndexInfo>();
  std::map<std::string, IndexedMeshFile> files;
  try {
    if (!ReadCadPoolIndex(dir, info.get(), &files)) return;
    for (const int count : info->point_counts) {
      indexed_points_[count] =
          std::make_unique<IndexedPoints>(JoinPaths(dir, StrCat("points_", count, ".bin")));
    }
  } catch (const Error& error) {
    LOG(WARNING) << "ignoring the pool index of " << root_ << ": " << error.what()
                 << " (rebuild it with `caoa library index`)";
    indexed_points_.clear();
    return;
  }
  // A model is current when its mesh file has the indexed size and modification time.
  for (const auto& [key, file] : files) {
    const auto entry = entries_.find(key);
    if (entry == entries_.end()) continue;
    IndexedMeshFile now;
    try {
      now = StatMeshFile(entry->second.obj_path);
    } catch (const Error&) {
      ++stale_index_entries_;
      continue;
    }
    if (now.size != file.size || now.mtime_ns != file.mtime_ns) {
      ++stale_index_entries_;
      continue;
    }
    mesh_hashes_[key] = file.sha256;
    indexed_current_.insert(key);
  }
  const int unindexed =
      static_cast<int>(entries_.size() - indexed_current_.size()) - stale_index_entries_;
  if (stale_index_entries_ > 0 || unindexed > 0) {
    LOG(WARNING) << "the pool index of " << root_ << " is stale: " << stale_index_entries_
                 << " models changed and " << unindexed << " are not indexed; they are read and "
                 << "embedded when used (rebuild it with `caoa library index --library " << root_
                 << "`)";
  }
  index_info_ = std::move(info);
}

const CadLibraryEntry& CadPool::Entry(const std::string& key) const {
  const auto it = entries_.find(key);
  CAOA_CHECK(it != entries_.end()) << "CAD model " << key << " is not in " << root_;
  return it->second;
}

std::vector<std::string> CadPool::KeysOfSynsets(const std::vector<std::string>& synsets) const {
  const std::set<std::string> wanted(synsets.begin(), synsets.end());
  std::vector<std::string> keys;
  for (const auto& [key, entry] : entries_) {
    if (wanted.count("*") || wanted.count(entry.synset)) keys.push_back(key);
  }
  return keys;
}

const CadModel* CadPool::Model(const std::string& key) {
  if (failures_.count(key)) return nullptr;
  if (const auto it = models_.find(key); it != models_.end()) return it->second.get();
  const auto entry = entries_.find(key);
  if (entry == entries_.end()) {
    failures_[key] = "not in the library " + root_;
    return nullptr;
  }
  try {
    auto model = std::make_unique<CadModel>(LoadCadModel(entry->second));
    model->category = entry->second.category;
    model->symmetry = entry->second.symmetry;
    model->split = entry->second.split;
    CAOA_CHECK_INPUT(model->mesh.SurfaceArea() > 0.0, entry->second.obj_path, "mesh has no area");
    return models_.emplace(key, std::move(model)).first->second.get();
  } catch (const Error& error) {
    LOG(WARNING) << "CAD model " << key << " skipped: " << error.what();
    failures_[key] = error.what();
    return nullptr;
  }
}

const std::string& CadPool::MeshHash(const std::string& key) {
  if (const auto it = mesh_hashes_.find(key); it != mesh_hashes_.end()) return it->second;
  std::string hash;
  const auto entry = entries_.find(key);
  if (entry != entries_.end()) {
    try {
      hash = Sha256OfFile(entry->second.obj_path);
    } catch (const Error& error) {
      LOG(WARNING) << "CAD model " << key << " skipped: " << error.what();
      failures_[key] = error.what();
    }
  }
  return mesh_hashes_.emplace(key, hash).first->second;
}

const Points* CadPool::SurfacePoints(const std::string& key, int count) {
  const auto cached = samples_.find({key, count});
  if (cached != samples_.end()) return &cached->second;
  const auto indexed = indexed_points_.find(count);
  if (indexed != indexed_points_.end() && indexed_current_.count(key) &&
      indexed->second->Contains(key)) {
    try {
      return &samples_.emplace(std::make_pair(key, count), indexed->second->Read(key))
                  .first->second;
    } catch (const Error& error) {
      LOG(WARNING) << "pool index: " << error.what() << "; sampling the mesh instead";
    }
  }
  const CadModel* model = Model(key);
  if (model == nullptr) return nullptr;
  // The seed the trainers use (align_train_command.cc), so inference sees the same sampling.
  Points points = SampleMeshPoints(model->mesh, count, DeriveSeed(7, key));
  return &samples_.emplace(std::make_pair(key, count), std::move(points)).first->second;
}

}  // namespace caoa
