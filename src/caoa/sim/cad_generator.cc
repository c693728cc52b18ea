#include "caoa/sim/cad_generator.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

#include "caoa/io/categories.h"
#include "caoa/sim/cad_shapes.h"
#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

// The categories with `models_per_large_category` models: the five most frequent real ones.
bool IsLargeCategory(const std::string& name) {
  static const std::set<std::string> large = {"chair", "table", "cabinet", "sofa", "bookshelf"};
  return large.count(name) > 0;
}

// 32 lowercase hex digits from two derived 64-bit hashes of (category, seed).
std::string DeriveModelId(const std::string& category, uint64_t seed) {
  const std::string tag = "caoa/cad_model_id/" + category;
  char buffer[33];
  std::snprintf(buffer, sizeof(buffer), "%016" PRIx64 "%016" PRIx64, DeriveSeed(seed, tag, 0),
                DeriveSeed(seed, tag, 1));
  return buffer;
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

CadCategory Category(const std::string& name, const Vector3f& median_extent_m,
                     const Vector3f& extent_spread) {
  return {name, SynsetOfCadCategory(name), median_extent_m, extent_spread};
}

}  // namespace

const std::vector<CadCategory>& AllCadCategories() {
  // Median real extents (x width, y height, z depth, metres) and spreads, measured on the real
  // S2C-Completion annotations (shared/data/real/s2c_completion/per_scene/*.json): extent =
  // 2 * bbox * trs.scale of every aligned model, grouped by catid_cad. The spread is the robust
  // standard deviation of log(extent) (interquartile range / 1.349), clamped to [0.05, 0.5]:
  // a few categories mix objects of very different sizes (bathtub 0.74 / 0.88 / 0.48 unclamped,
  // printer height 0.81, display depth 0.61, table width 0.53).
  // The synsets come from io/categories.h, so that real ShapeNet models of these synsets get the
  // same category names.
  static const std::vector<CadCategory> categories = {
      Category("bathtub", {0.65f, 0.35f, 0.44f}, {0.5f, 0.5f, 0.48f}),
      Category("bookshelf", {0.88f, 1.21f, 0.32f}, {0.25f, 0.5f, 0.27f}),
      Category("cabinet", {0.80f, 0.87f, 0.58f}, {0.34f, 0.23f, 0.27f}),
      Category("chair", {0.53f, 0.84f, 0.56f}, {0.24f, 0.12f, 0.19f}),
      Category("display", {0.55f, 0.45f, 0.16f}, {0.2f, 0.14f, 0.5f}),
      Category("sofa", {1.78f, 0.77f, 0.78f}, {0.32f, 0.13f, 0.19f}),
      Category("table", {1.18f, 0.70f, 0.68f}, {0.5f, 0.22f, 0.32f}),
      Category("trashbin", {0.35f, 0.35f, 0.26f}, {0.28f, 0.5f, 0.23f}),
      // The benchmark's "other" group: each kind keeps its own real ShapeNet synset.
      Category("bed", {1.46f, 1.12f, 2.10f}, {0.3f, 0.21f, 0.05f}),
      Category("file_cabinet", {0.45f, 0.67f, 0.54f}, {0.5f, 0.36f, 0.28f}),
      Category("lamp", {0.34f, 0.64f, 0.35f}, {0.34f, 0.24f, 0.33f}),
      Category("box", {0.40f, 0.30f, 0.33f}, {0.27f, 0.38f, 0.25f}),
      Category("bag", {0.35f, 0.49f, 0.28f}, {0.15f, 0.09f, 0.26f}),
      Category("printer", {0.50f, 0.56f, 0.56f}, {0.32f, 0.5f, 0.5f}),
      Category("washer", {0.65f, 1.05f, 0.72f}, {0.06f, 0.05f, 0.15f}),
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

}  // namespace caoa
