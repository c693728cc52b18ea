#include "caoa/sim/cad_library.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

#include "caoa/io/categories.h"
#include "caoa/io/json.h"
#include "caoa/io/obj.h"
#include "caoa/sim/cad_shapes.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

constexpr char kIndexFileName[] = "caoa_library.json";
constexpr char kObjFileName[] = "model_normalized.obj";
constexpr char kMetaFileName[] = "model_normalized.json";

// The categories with `models_per_large_category` models: the five most frequent real ones.
bool IsLargeCategory(const std::string& name) {
  static const std::set<std::string> large = {"chair", "table", "cabinet", "sofa", "bookshelf"};
  return large.count(name) > 0;
}

std::string ModelFolder(const std::string& root, const std::string& synset,
                        const std::string& model_id) {
  return JoinPaths(JoinPaths(JoinPaths(root, synset), model_id), "models");
}

// 32 lowercase hex digits from two derived 64-bit hashes of (category, seed).
std::string DeriveModelId(const std::string& category, uint64_t seed) {
  const std::string tag = "caoa/cad_model_id/" + category;
  char buffer[33];
  std::snprintf(buffer, sizeof(buffer), "%016" PRIx64 "%016" PRIx64, DeriveSeed(seed, tag, 0),
                DeriveSeed(seed, tag, 1));
  return buffer;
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

// The caoa category of a synset ("03001627" -> "chair"); for synsets outside the procedural
// library, the benchmark class ("other").
std::string CategoryOfSynset(const std::string& synset) {
  for (const CadCategory& category : AllCadCategories()) {
    if (category.synset == synset) return category.name;
  }
  return BenchmarkClassName(BenchmarkClassOfSynset(synset));
}

// Marks round(test_fraction * n) of the models of one category as "test": those with the
// smallest hash of (library seed, model key), so the split is fixed per model.
void AssignSplit(uint64_t seed, double test_fraction, std::vector<CadModel>* models) {
  std::vector<std::pair<uint64_t, size_t>> ranked;
  for (size_t i = 0; i < models->size(); ++i) {
    ranked.emplace_back(DeriveSeed(seed, "caoa/cad_split/" + (*models)[i].Key()), i);
  }
  std::sort(ranked.begin(), ranked.end());
  const size_t test_count =
      static_cast<size_t>(std::llround(test_fraction * static_cast<double>(models->size())));
  for (size_t rank = 0; rank < ranked.size(); ++rank) {
    (*models)[ranked[rank].second].split = rank < test_count ? "test" : "train";
  }
}

std::string RequireStringField(const Json& entry, const char* key, const std::string& path,
                               const std::string& where) {
  return RequireString(RequireField(entry, key, path, where), path, where + "." + key);
}

CadLibraryEntry ParseIndexEntry(const Json& entry, const std::string& root, const std::string& path,
                                const std::string& where) {
  CadLibraryEntry out;
  out.synset = RequireStringField(entry, "synset", path, where);
  out.model_id = RequireStringField(entry, "model_id", path, where);
  out.category = RequireStringField(entry, "category", path, where);
  out.variant = RequireStringField(entry, "variant", path, where);
  out.split = RequireStringField(entry, "split", path, where);
  const std::string symmetry = RequireStringField(entry, "symmetry", path, where);
  RequireVector<3>(RequireField(entry, "bbox", path, where), path, where + ".bbox");
  RequireVector<3>(RequireField(entry, "center", path, where), path, where + ".center");
  CAOA_CHECK_INPUT(IsSafePathComponent(out.synset) && IsSafePathComponent(out.model_id), path,
                   where << ": synset '" << out.synset << "' / model_id '" << out.model_id
                         << "' is not a plain folder name");
  CAOA_CHECK_INPUT(out.split == "train" || out.split == "test", path,
                   where << ".split: expected \"train\" or \"test\", got \"" << out.split << "\"");
  try {
    out.symmetry = ParseSymmetry(symmetry);
  } catch (const Error&) {
    throw InputError(path, where + ".symmetry: unknown label \"" + symmetry + "\"");
  }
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
      entry.category = CategoryOfSynset(entry.synset);
      entry.variant = "shapenet";
      entry.split = "test";
      entry.obj_path = obj_path;
      entries.push_back(std::move(entry));
    }
  }
  return entries;
}

}  // namespace

const std::vector<CadCategory>& AllCadCategories() {
  // Median real extents (x width, y height, z depth, metres) and spreads, measured on the real
  // S2C-Completion annotations (shared/data/real/s2c_completion/per_scene/*.json): extent =
  // 2 * bbox * trs.scale of every aligned model, grouped by catid_cad. The spread is the robust
  // standard deviation of log(extent) (interquartile range / 1.349), clamped to [0.05, 0.5]:
  // a few categories mix objects of very different sizes (bathtub 0.74 / 0.88 / 0.48 unclamped,
  // printer height 0.81, display depth 0.61, table width 0.53).
  static const std::vector<CadCategory> categories = {
      {"bathtub", "02808440", {0.65f, 0.35f, 0.44f}, {0.5f, 0.5f, 0.48f}},
      {"bookshelf", "02871439", {0.88f, 1.21f, 0.32f}, {0.25f, 0.5f, 0.27f}},
      {"cabinet", "02933112", {0.80f, 0.87f, 0.58f}, {0.34f, 0.23f, 0.27f}},
      {"chair", "03001627", {0.53f, 0.84f, 0.56f}, {0.24f, 0.12f, 0.19f}},
      {"display", "03211117", {0.55f, 0.45f, 0.16f}, {0.2f, 0.14f, 0.5f}},
      {"sofa", "04256520", {1.78f, 0.77f, 0.78f}, {0.32f, 0.13f, 0.19f}},
      {"table", "04379243", {1.18f, 0.70f, 0.68f}, {0.5f, 0.22f, 0.32f}},
      {"trashbin", "02747177", {0.35f, 0.35f, 0.26f}, {0.28f, 0.5f, 0.23f}},
      // The benchmark's "other" group: each kind keeps its own real ShapeNet synset. "box" is
      // the basket synset (02801938), the box-like containers of the real annotations.
      {"bed", "02818832", {1.46f, 1.12f, 2.10f}, {0.3f, 0.21f, 0.05f}},
      {"file_cabinet", "03337140", {0.45f, 0.67f, 0.54f}, {0.5f, 0.36f, 0.28f}},
      {"lamp", "03636649", {0.34f, 0.64f, 0.35f}, {0.34f, 0.24f, 0.33f}},
      {"box", "02801938", {0.40f, 0.30f, 0.33f}, {0.27f, 0.38f, 0.25f}},
      {"bag", "02773838", {0.35f, 0.49f, 0.28f}, {0.15f, 0.09f, 0.26f}},
      {"printer", "04004475", {0.50f, 0.56f, 0.56f}, {0.32f, 0.5f, 0.5f}},
      {"washer", "04554684", {0.65f, 1.05f, 0.72f}, {0.06f, 0.05f, 0.15f}},
  };
  return categories;
}

const CadCategory& FindCadCategory(const std::string& name) {
  for (const CadCategory& category : AllCadCategories()) {
    if (category.name == name) return category;
  }
  CAOA_CHECK(false) << "unknown CAD category '" << name << "'";
  return AllCadCategories().front();  // Unreachable: the check throws.
}

void CadLibraryOptions::Check() const {
  CAOA_CHECK_INPUT(models_per_large_category >= 1 && models_per_small_category >= 1,
                   "CAD library options", "models per category must be at least 1");
  CAOA_CHECK_INPUT(test_fraction >= 0.0 && test_fraction <= 1.0, "CAD library options",
                   "test_fraction must be in [0, 1], got " << test_fraction);
}

CadModel GenerateCadModel(const std::string& category, uint64_t seed) {
  const CadCategory& info = FindCadCategory(category);
  Rng rng(DeriveSeed(seed, "caoa/cad_model/" + category));
  cad_shapes::GeneratedShape shape = cad_shapes::GenerateShape(category, &rng);
  CadModel model;
  model.synset = info.synset;
  model.model_id = DeriveModelId(category, seed);
  model.category = category;
  model.variant = std::move(shape.variant);
  model.symmetry = shape.symmetry;
  model.mesh = std::move(shape.mesh);
  NormalizeToShapeNetFrame(&model.mesh);
  ComputeModelBox(&model);
  return model;
}

std::vector<CadModel> GenerateCadLibrary(const CadLibraryOptions& options) {
  options.Check();
  std::vector<CadModel> library;
  std::set<std::string> keys;
  for (const CadCategory& category : AllCadCategories()) {
    const int count = IsLargeCategory(category.name) ? options.models_per_large_category
                                                     : options.models_per_small_category;
    std::vector<CadModel> models;
    models.reserve(count);
    for (int i = 0; i < count; ++i) {
      const uint64_t seed = DeriveSeed(options.seed, "caoa/cad_library/" + category.name, i);
      models.push_back(GenerateCadModel(category.name, seed));
      CAOA_CHECK(keys.insert(models.back().Key()).second)
          << "model id collision " << models.back().Key();
    }
    AssignSplit(options.seed, options.test_fraction, &models);
    for (CadModel& model : models) library.push_back(std::move(model));
  }
  return library;
}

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

void WriteCadLibrary(const std::string& root, const std::vector<CadModel>& models) {
  CreateDirectories(root);
  Json index = Json::array();
  for (const CadModel& model : models) {
    CAOA_CHECK(IsSafePathComponent(model.synset) && IsSafePathComponent(model.model_id))
        << "bad model key " << model.Key();
    const std::string folder = ModelFolder(root, model.synset, model.model_id);
    CreateDirectories(folder);
    WriteObj(JoinPaths(folder, kObjFileName), model.mesh,
             "caoa procedural CAD model " + model.Key() + " " + model.variant);
    const Aabb box = Aabb::FromPoints(model.mesh.vertices);
    const Json meta = {{"id", model.model_id},
                       {"numVertices", model.mesh.NumVertices()},
                       {"min", VectorJson(box.min)},
                       {"max", VectorJson(box.max)},
                       {"centroid", VectorJson(Centroid(model.mesh.vertices))}};
    WriteJsonFile(JoinPaths(folder, kMetaFileName), meta, -1);
    index.push_back({{"synset", model.synset},
                     {"model_id", model.model_id},
                     {"category", model.category},
                     {"variant", model.variant},
                     {"symmetry", SymmetryLabel(model.symmetry)},
                     {"split", model.split},
                     {"bbox", VectorJson(model.bbox_half_extent)},
                     {"center", VectorJson(model.bbox_center)}});
  }
  // Written last, so that an index never lists a model whose files are not complete.
  WriteJsonFile(JoinPaths(root, kIndexFileName), index, 1);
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
