#include "caoa/io/cad_library.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "caoa/geometry/primitives.h"
#include "caoa/io/categories.h"
#include "caoa/io/json.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

// A model built from a primitive (the procedural models are sim's, see sim/cad_generator_test.cc).
CadModel TestModel(const std::string& synset, const std::string& model_id,
                   const std::string& category, Symmetry symmetry, const std::string& split,
                   TriangleMesh mesh) {
  CadModel model;
  model.synset = synset;
  model.model_id = model_id;
  model.category = category;
  model.variant = category + "/test";
  model.symmetry = symmetry;
  model.split = split;
  model.mesh = std::move(mesh);
  NormalizeToShapeNetFrame(&model.mesh);
  ComputeModelBox(&model);
  return model;
}

// Three models of three categories (a chair, a table, and a bed of the "other" group).
std::vector<CadModel> TestModels() {
  return {TestModel("03001627", "0123456789abcdef0123456789abcd01", "chair", Symmetry::kNone,
                    "train", MakeBox({0, 0, 0}, {0.5f, 0.9f, 0.5f})),
          TestModel("04379243", "0123456789abcdef0123456789abcd02", "table", Symmetry::kRotate4,
                    "test", MakeCylinderY({0, 0, 0}, 0.4f, 0.7f, 24)),
          TestModel("02818832", "0123456789abcdef0123456789abcd03", "bed", Symmetry::kRotate2,
                    "train", MakeBox({0, 0, 0}, {1.4f, 0.6f, 2.0f}))};
}

TEST(CadCategories, SynsetsAndNamesAreInverse) {
  EXPECT_EQ(SynsetOfCadCategory("chair"), "03001627");
  EXPECT_EQ(SynsetOfCadCategory("box"), "02801938");  // ShapeNet's basket synset.
  for (const char* name :
       {"bathtub", "bookshelf", "cabinet", "chair", "display", "sofa", "table", "trashbin", "bed",
        "file_cabinet", "lamp", "box", "bag", "printer", "washer"}) {
    EXPECT_EQ(CadCategoryOfSynset(SynsetOfCadCategory(name)), name);
  }
  // A synset of no named category gets its benchmark class.
  EXPECT_EQ(CadCategoryOfSynset("03797390"), "other");  // Mug.
  EXPECT_THROW(SynsetOfCadCategory("spaceship"), Error);
}

TEST(CadModel, NormalizeToShapeNetFrameCentresAndScalesToUnitDiagonal) {
  TriangleMesh mesh = MakeBox({1, 2, 3}, {3, 3, 5});
  NormalizeToShapeNetFrame(&mesh);
  const Aabb box = Aabb::FromPoints(mesh.vertices);
  EXPECT_NEAR(box.Extent().norm(), 1.0, 1e-6);
  EXPECT_LT(box.Center().norm(), 1e-7);
  EXPECT_NEAR(box.Extent().x() / box.Extent().y(), 2.0, 1e-5);  // Uniform scale.
  TriangleMesh empty;
  EXPECT_THROW(NormalizeToShapeNetFrame(&empty), Error);
}

TEST(CadLibrary, WriteListLoadRoundTrip) {
  ScopedTempDir dir;
  const std::vector<CadModel> models = TestModels();
  WriteCadLibrary(dir.path(), models);
  ASSERT_TRUE(FileExists(dir.File("caoa_library.json")));

  const std::vector<CadLibraryEntry> entries = ListCadLibrary(dir.path());
  ASSERT_EQ(entries.size(), models.size());
  for (size_t i = 0; i < models.size(); ++i) {
    const CadModel& original = models[i];
    const CadLibraryEntry& entry = entries[i];
    SCOPED_TRACE(original.Key());
    EXPECT_EQ(entry.Key(), original.Key());
    EXPECT_EQ(entry.category, original.category);
    EXPECT_EQ(entry.variant, original.variant);
    EXPECT_EQ(entry.split, original.split);
    EXPECT_EQ(entry.symmetry, original.symmetry);
    EXPECT_EQ(entry.obj_path, dir.path() + "/" + original.synset + "/" + original.model_id +
                                  "/models/model_normalized.obj");
    const CadModel loaded = LoadCadModel(entry);
    ASSERT_EQ(loaded.mesh.NumVertices(), original.mesh.NumVertices());
    EXPECT_EQ(loaded.mesh.faces, original.mesh.faces);
    for (size_t v = 0; v < loaded.mesh.NumVertices(); ++v) {
      ASSERT_LT((loaded.mesh.vertices[v] - original.mesh.vertices[v]).norm(), 1e-6);
    }
    EXPECT_LT((loaded.bbox_half_extent - original.bbox_half_extent).norm(), 1e-6);
    EXPECT_EQ(loaded.symmetry, original.symmetry);

    // The ShapeNet-style metadata beside the OBJ.
    const Json meta = ReadJsonFile(Dirname(entry.obj_path) + "/model_normalized.json");
    EXPECT_EQ(meta.at("id").get<std::string>(), original.model_id);
    EXPECT_EQ(meta.at("numVertices").get<size_t>(), original.mesh.NumVertices());
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(meta.at("min")[axis].get<double>(),
                  original.bbox_center[axis] - original.bbox_half_extent[axis], 1e-6);
      EXPECT_NEAR(meta.at("max")[axis].get<double>(),
                  original.bbox_center[axis] + original.bbox_half_extent[axis], 1e-6);
    }
    EXPECT_EQ(meta.at("centroid").size(), 3u);
  }
}

TEST(CadLibrary, WithoutAnIndexTheFoldersAreScannedLikeShapeNet) {
  ScopedTempDir dir;
  std::vector<CadModel> models = TestModels();
  WriteCadLibrary(dir.path(), models);
  std::filesystem::remove(dir.File("caoa_library.json"));
  std::filesystem::create_directories(dir.File("03001627/empty_model_folder"));  // Skipped.
  const std::vector<CadLibraryEntry> entries = ListCadLibrary(dir.path());
  ASSERT_EQ(entries.size(), models.size());
  std::sort(models.begin(), models.end(),
            [](const CadModel& a, const CadModel& b) { return a.Key() < b.Key(); });
  for (size_t i = 0; i < entries.size(); ++i) {
    EXPECT_EQ(entries[i].Key(), models[i].Key());
    EXPECT_EQ(entries[i].category, models[i].category);
    EXPECT_EQ(entries[i].split, "test");
    EXPECT_EQ(entries[i].symmetry, Symmetry::kNone);
    EXPECT_EQ(LoadCadModel(entries[i]).mesh.faces, models[i].mesh.faces);
  }
  EXPECT_THROW(ListCadLibrary(dir.File("missing")), InputError);
}

// Replaces the index of the library in `root` by `index_text` and expects ListCadLibrary to
// throw an InputError naming the index and containing `expected`.
void ExpectIndexError(const std::string& root, const std::string& index_text,
                      const std::string& expected) {
  const std::string index_path = root + "/caoa_library.json";
  WriteTestFile(index_path, index_text);
  try {
    ListCadLibrary(root);
    ADD_FAILURE() << "no error for index: " << index_text;
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), index_path);
    EXPECT_NE(std::string(error.what()).find(expected), std::string::npos) << error.what();
  }
}

TEST(CadLibrary, CorruptIndexGivesInputErrorNamingTheFile) {
  ScopedTempDir dir;
  const std::vector<CadModel> models = TestModels();
  WriteCadLibrary(dir.path(), models);
  const CadModel& model = models.front();
  const Json entry = {{"synset", model.synset},     {"model_id", model.model_id},
                      {"category", model.category}, {"variant", model.variant},
                      {"symmetry", "__SYM_NONE"},   {"split", "train"},
                      {"bbox", {0.1, 0.2, 0.3}},    {"center", {0, 0, 0}}};
  const auto with = [&](const char* key, const Json& value) {
    Json e = entry;
    e[key] = value;
    return Json::array({e}).dump();
  };
  const std::string root = dir.path();
  ExpectIndexError(root, "[{\"synset\": ", "invalid JSON");
  ExpectIndexError(root, "", "empty file");
  ExpectIndexError(root, "{\"models\": []}", "expected a JSON array");
  ExpectIndexError(root, with("synset", 3001627), "[0].synset: expected a string");
  ExpectIndexError(root, with("symmetry", "__SYM_ROTATE_UP_3"), "[0].symmetry: unknown label");
  ExpectIndexError(root, with("split", "dev"), "[0].split");
  ExpectIndexError(root, with("labelled", "yes"), "[0].labelled");
  ExpectIndexError(root, with("appearances", -2), "[0].appearances");
  ExpectIndexError(root, with("conflicts", 1), "[0].conflicts");  // More than 0 appearances.
  ExpectIndexError(root, with("bbox", Json::array({1, 2})), "[0].bbox");
  ExpectIndexError(root, with("model_id", "../../etc"), "not a plain folder name");
  ExpectIndexError(root, with("model_id", "0123456789abcdef0123456789abcdef"),
                   "model file missing");
  ExpectIndexError(root, Json::array({entry, entry}).dump(), "duplicate model");
  Json missing = entry;
  missing.erase("variant");
  ExpectIndexError(root, Json::array({missing}).dump(), "missing field 'variant'");
  // The untouched entry is fine.
  WriteTestFile(dir.File("caoa_library.json"), Json::array({entry}).dump());
  EXPECT_EQ(ListCadLibrary(root).size(), 1u);
}

TEST(CadLibrary, RealShapeNetModelsListAndLoadThroughTheSameCode) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string root = RealDataDir() + "/shapenet";
  const std::vector<CadLibraryEntry> entries = ListCadLibrary(root);
  ASSERT_EQ(entries.size(), 6u);
  std::map<std::string, int> per_synset;
  for (const CadLibraryEntry& entry : entries) {
    SCOPED_TRACE(entry.Key());
    ++per_synset[entry.synset];
    EXPECT_EQ(entry.split, "test");
    EXPECT_EQ(entry.variant, "shapenet");
    const CadModel model = LoadCadModel(entry);
    EXPECT_GT(model.mesh.NumFaces(), 100u);
    // ShapeNetCore v2 normalisation: unit box diagonal (its box is not exactly centred).
    EXPECT_NEAR((2.0f * model.bbox_half_extent).norm(), 1.0, 0.01);
    if (entry.synset == "03001627") EXPECT_EQ(entry.category, "chair");
  }
  EXPECT_EQ(per_synset["03001627"], 4);
  EXPECT_EQ(per_synset["04379243"], 1);
  EXPECT_EQ(per_synset["02747177"], 1);
}

}  // namespace
}  // namespace caoa
