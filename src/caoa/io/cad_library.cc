#include "caoa/io/cad_library.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "caoa/io/categories.h"
#include "caoa/io/json.h"
#include "caoa/io/obj.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"

namespace caoa {
namespace {

constexpr char kIndexFileName[] = "caoa_library.json";
constexpr char kObjFileName[] = "model_normalized.obj";
constexpr char kMetaFileName[] = "model_normalized.json";

std::string ModelFolder(const std::string& root, const std::string& synset,
                        const std::string& model_id) {
  return JoinPaths(JoinPaths(JoinPaths(root, synset), model_id), "models");
}

// A folder name that cannot escape the library root (ids and synsets are hex / digits).
bool IsSafePathComponent(const std::string& name) {
  if (name.empty() || name == "." || name == "..") return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' ||
           c == '-';
  });
}

Json VectorJson(const Vector3f& v) { return Json::array({v.x(), v.y(), v.z()}); }

bool IsCadSplit(const std::string& split) {
  return split == "train" || split == "val" || split == "test";
}

// One index entry; the label fields only where they differ from the defaults, so that
// procedural indexes keep the bytes they had before the fields existed.
Json IndexEntryJson(const std::string& synset, const std::string& model_id,
                    const std::string& category, const std::string& variant, Symmetry symmetry,
                    const std::string& split, bool labelled, int appearances, int conflicts,
                    const Vector3f& bbox, const Vector3f& center) {
  Json entry = {{"synset", synset},
                {"model_id", model_id},
                {"category", category},
                {"variant", variant},
                {"symmetry", SymmetryLabel(symmetry)},
                {"split", split},
                {"bbox", VectorJson(bbox)},
                {"center", VectorJson(center)}};
  if (!labelled) entry["labelled"] = false;
  if (appearances > 0 || conflicts > 0) {
    entry["appearances"] = appearances;
    entry["conflicts"] = conflicts;
  }
  return entry;
}

std::string RequireStringField(const Json& entry, const char* key, const std::string& path,
                               const std::string& where) {
  return RequireString(RequireField(entry, key, path, where), path, where + "." + key);
}

CadLibraryEntry ParseIndexEntry(const Json& entry, const std::string& root, const std::string& path,
                                const std::string& where) {
  CAOA_CHECK_INPUT(entry.is_object(), path, where << ": expected an object");
  CadLibraryEntry out;
  out.synset = RequireStringField(entry, "synset", path, where);
  out.model_id = RequireStringField(entry, "model_id", path, where);
  out.category = RequireStringField(entry, "category", path, where);
  out.variant = RequireStringField(entry, "variant", path, where);
  out.split = RequireStringField(entry, "split", path, where);
  const std::string symmetry = RequireStringField(entry, "symmetry", path, where);
  out.bbox_half_extent =
      RequireVector<3>(RequireField(entry, "bbox", path, where), path, where + ".bbox")
          .cast<float>();
  out.bbox_center =
      RequireVector<3>(RequireField(entry, "center", path, where), path, where + ".center")
          .cast<float>();
  out.has_box = true;
  CAOA_CHECK_INPUT(IsSafePathComponent(out.synset) && IsSafePathComponent(out.model_id), path,
                   where << ": synset '" << out.synset << "' / model_id '" << out.model_id
                         << "' is not a plain folder name");
  CAOA_CHECK_INPUT(
      IsCadSplit(out.split), path,
      where << ".split: expected \"train\", \"val\" or \"test\", got \"" << out.split << "\"");
  try {
    out.symmetry = ParseSymmetry(symmetry);
  } catch (const Error&) {
    throw InputError(path, where + ".symmetry: unknown label \"" + symmetry + "\"");
  }
  // Optional label fields (absent in older and procedural indexes).
  if (entry.contains("labelled")) {
    CAOA_CHECK_INPUT(entry["labelled"].is_boolean(), path,
                     where << ".labelled: expected true or false");
    out.labelled = entry["labelled"].get<bool>();
  }
  if (entry.contains("appearances")) {
    out.appearances = RequireInt(entry["appearances"], path, where + ".appearances", 0);
  }
  if (entry.contains("conflicts")) {
    out.conflicts = RequireInt(entry["conflicts"], path, where + ".conflicts", 0);
  }
  CAOA_CHECK_INPUT(out.conflicts <= out.appearances, path,
                   where << ".conflicts: " << out.conflicts << " conflicting of " << out.appearances
                         << " appearances");
  out.obj_path = JoinPaths(ModelFolder(root, out.synset, out.model_id), kObjFileName);
  CAOA_CHECK_INPUT(FileExists(out.obj_path), path,
                   where << ": model file missing: " << out.obj_path);
  return out;
}

std::vector<CadLibraryEntry> ReadLibraryIndex(const std::string& root) {
  const std::string path = JoinPaths(root, kIndexFileName);
  const Json index = ReadJsonFile(path);
  CAOA_CHECK_INPUT(index.is_array(), path, "expected a JSON array of models");
  std::vector<CadLibraryEntry> entries;
  std::set<std::string> keys;
  for (size_t i = 0; i < index.size(); ++i) {
    const std::string where = "[" + std::to_string(i) + "]";
    entries.push_back(ParseIndexEntry(index[i], root, path, where));
    CAOA_CHECK_INPUT(keys.insert(entries.back().Key()).second, path,
                     where << ": duplicate model " << entries.back().Key());
  }
  return entries;
}

// Real ShapeNet layout: every <synset>/<id>/models/model_normalized.obj below the root.
std::vector<CadLibraryEntry> ScanShapeNetFolders(const std::string& root) {
  std::vector<CadLibraryEntry> entries;
  for (const std::string& synset_dir : ListDirectories(root)) {
    for (const std::string& model_dir : ListDirectories(synset_dir)) {
      const std::string obj_path = JoinPaths(JoinPaths(model_dir, "models"), kObjFileName);
      if (!FileExists(obj_path)) continue;
      CadLibraryEntry entry;
      entry.synset = Basename(synset_dir);
      entry.model_id = Basename(model_dir);
      entry.category = CadCategoryOfSynset(entry.synset);
      entry.variant = "shapenet";
      entry.split = "test";
      entry.labelled = false;
      entry.obj_path = obj_path;
      entries.push_back(std::move(entry));
    }
  }
  return entries;
}

}  // namespace

void NormalizeToShapeNetFrame(TriangleMesh* mesh) {
  CAOA_CHECK(!mesh->vertices.empty()) << "cannot normalise an empty mesh";
  const Aabb box = Aabb::FromPoints(mesh->vertices);
  const Eigen::Vector3d center = box.Center().cast<double>();
  const double diagonal = (box.max.cast<double>() - box.min.cast<double>()).norm();
  CAOA_CHECK(diagonal > 0.0 && std::isfinite(diagonal)) << "degenerate mesh box";
  for (Vector3f& v : mesh->vertices) {
    v = ((v.cast<double>() - center) / diagonal).cast<float>();
  }
}

void ComputeModelBox(CadModel* model) {
  CAOA_CHECK(!model->mesh.vertices.empty()) << "model " << model->Key() << " has no vertices";
  const Aabb box = Aabb::FromPoints(model->mesh.vertices);
  model->bbox_half_extent = 0.5f * box.Extent();
  model->bbox_center = box.Center();
}

std::string CadModelFolder(const std::string& root, const std::string& synset,
                           const std::string& model_id) {
  return ModelFolder(root, synset, model_id);
}

void WriteCadModelFiles(const std::string& root, const CadModel& model,
                        const std::string& obj_comment) {
  CAOA_CHECK(IsSafePathComponent(model.synset) && IsSafePathComponent(model.model_id))
      << "bad model key " << model.Key();
  const std::string folder = ModelFolder(root, model.synset, model.model_id);
  CreateDirectories(folder);
  WriteObj(JoinPaths(folder, kObjFileName), model.mesh, obj_comment);
  const Aabb box = Aabb::FromPoints(model.mesh.vertices);
  const Json meta = {{"id", model.model_id},
                     {"numVertices", model.mesh.NumVertices()},
                     {"min", VectorJson(box.min)},
                     {"max", VectorJson(box.max)},
                     {"centroid", VectorJson(Centroid(model.mesh.vertices))}};
  WriteJsonFile(JoinPaths(folder, kMetaFileName), meta, -1);
}

namespace {

// A model's index entry: its labels and box (the mesh is not used).
CadLibraryEntry IndexEntryOfModel(const CadModel& model) {
  CadLibraryEntry entry;
  entry.synset = model.synset;
  entry.model_id = model.model_id;
  entry.category = model.category;
  entry.variant = model.variant;
  entry.split = model.split;
  entry.symmetry = model.symmetry;
  entry.labelled = model.labelled;
  entry.appearances = model.appearances;
  entry.conflicts = model.conflicts;
  entry.has_box = true;
  entry.bbox_half_extent = model.bbox_half_extent;
  entry.bbox_center = model.bbox_center;
  return entry;
}

}  // namespace

void WriteCadLibrary(const std::string& root, const std::vector<CadModel>& models) {
  CreateDirectories(root);
  for (const CadModel& model : models) {
    WriteCadModelFiles(root, model,
                       "caoa procedural CAD model " + model.Key() + " " + model.variant);
  }
  // Written last, so that an index never lists a model whose files are not complete.
  std::vector<CadLibraryEntry> entries;
  for (const CadModel& model : models) entries.push_back(IndexEntryOfModel(model));
  WriteCadLibraryIndex(root, entries);
}

std::string CadLibraryIndexPath(const std::string& root) { return JoinPaths(root, kIndexFileName); }

void WriteCadLibraryIndex(const std::string& root, const std::vector<CadLibraryEntry>& entries) {
  Json index = Json::array();
  for (const CadLibraryEntry& e : entries) {
    CAOA_CHECK(e.has_box) << "index entry " << e.Key() << " without a box";
    CAOA_CHECK(IsSafePathComponent(e.synset) && IsSafePathComponent(e.model_id) &&
               IsCadSplit(e.split))
        << "bad index entry " << e.Key() << " (split '" << e.split << "')";
    index.push_back(IndexEntryJson(e.synset, e.model_id, e.category, e.variant, e.symmetry, e.split,
                                   e.labelled, e.appearances, e.conflicts, e.bbox_half_extent,
                                   e.bbox_center));
  }
  WriteJsonFile(CadLibraryIndexPath(root), index, 1);
}

std::vector<CadLibraryEntry> ListCadLibrary(const std::string& root) {
  CAOA_CHECK_INPUT(DirectoryExists(root), root, "CAD library folder not found");
  if (FileExists(JoinPaths(root, kIndexFileName))) return ReadLibraryIndex(root);
  return ScanShapeNetFolders(root);
}

CadModel LoadCadModel(const CadLibraryEntry& entry) {
  CadModel model;
  model.synset = entry.synset;
  model.model_id = entry.model_id;
  model.category = entry.category;
  model.variant = entry.variant;
  model.symmetry = entry.symmetry;
  model.split = entry.split;
  model.labelled = entry.labelled;
  model.appearances = entry.appearances;
  model.conflicts = entry.conflicts;
  model.mesh = ReadObj(entry.obj_path);
  CAOA_CHECK_INPUT(!model.mesh.empty(), entry.obj_path, "model has no faces");
  ComputeModelBox(&model);
  return model;
}

bool TryLoadCadModel(const CadLibraryEntry& entry, CadModel* model, std::string* reason) {
  try {
    *model = LoadCadModel(entry);
  } catch (const InputError& error) {
    *reason = error.what();
    return false;
  }
  if (!(model->mesh.SurfaceArea() > 0.0)) {
    *reason = entry.obj_path + ": mesh has no area";
    return false;
  }
  return true;
}

std::vector<CadModel> LoadCadModelsSkippingBroken(const std::vector<CadLibraryEntry>& entries,
                                                  std::vector<std::string>* skipped) {
  std::vector<CadModel> models;
  for (const CadLibraryEntry& entry : entries) {
    CadModel model;
    std::string reason;
    if (TryLoadCadModel(entry, &model, &reason)) {
      models.push_back(std::move(model));
      continue;
    }
    LOG(WARNING) << "CAD model " << entry.Key() << " skipped: " << reason;
    if (skipped != nullptr) skipped->push_back(entry.Key() + ": " + reason);
  }
  return models;
}

}  // namespace caoa
