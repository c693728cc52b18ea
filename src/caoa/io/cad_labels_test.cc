#include "caoa/io/cad_labels.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <map>
#include <string>
#include <vector>

#include "caoa/io/json.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

constexpr char kTetrahedron[] =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";

AlignedModel Model(const std::string& catid, const std::string& id, Symmetry sym) {
  AlignedModel model;
  model.catid_cad = catid;
  model.id_cad = id;
  model.sym = sym;
  return model;
}

ScanAnnotation Scan(const std::string& id, std::vector<AlignedModel> models) {
  ScanAnnotation scan;
  scan.id_scan = id;
  scan.aligned_models = std::move(models);
  return scan;
}

// Three scans and a ScanNet meta folder: scene0001_00 train, scene0002_00 val, scene0003_00 test,
// scene0004_00 on no list.
struct SyntheticAnnotations {
  ScopedTempDir dir;
  std::string per_scene, meta;
  SyntheticAnnotations() {
    per_scene = dir.File("per_scene");
    meta = dir.File("meta");
    CreateDirectories(per_scene);
    CreateDirectories(meta);
    const Symmetry none = Symmetry::kNone, two = Symmetry::kRotate2, four = Symmetry::kRotate4;
    const std::vector<ScanAnnotation> scans = {
        // a: 2-fold twice, none once (majority 2-fold, one conflict); train + val -> train.
        // b: none once, 4-fold once (tie -> none, one conflict); val only -> val.
        // c: test only; d: unlisted only; both -> test.
        Scan("scene0001_00", {Model("04379243", "a", two), Model("04379243", "a", two)}),
        Scan("scene0002_00", {Model("04379243", "a", none), Model("03001627", "b", none),
                              Model("03001627", "b", four)}),
        Scan("scene0003_00", {Model("02747177", "c", Symmetry::kRotateInf)}),
        Scan("scene0004_00", {Model("02747177", "d", two)}),
    };
    for (const ScanAnnotation& scan : scans) {
      WriteS2cScene(JoinPaths(per_scene, scan.id_scan + ".json"), scan);
    }
    WriteTestFile(JoinPaths(meta, "scannetv2_train.txt"), "scene0001_00\nscene0009_00\n");
    WriteTestFile(JoinPaths(meta, "scannetv2_val.txt"), "scene0002_00\r\n\n");
    WriteTestFile(JoinPaths(meta, "scannetv2_test.txt"), "scene0003_00\n");
  }
};

TEST(CadLabels, MajorityTieConflictsAndSplits) {
  SyntheticAnnotations data;
  const CadLabelTable table = ReadCadLabels({data.per_scene, data.meta});
  EXPECT_EQ(table.scans, 4);
  EXPECT_EQ(table.scans_unlisted, 1);
  ASSERT_EQ(table.models.size(), 4u);
  const CadLabel& a = table.models.at("04379243_a");
  EXPECT_EQ(a.symmetry, Symmetry::kRotate2);
  EXPECT_EQ(a.appearances, 3);
  EXPECT_EQ(a.conflicts, 1);
  EXPECT_EQ(a.label_counts[0], 1);
  EXPECT_EQ(a.label_counts[1], 2);
  EXPECT_EQ(a.scenes, (std::set<std::string>{"scene0001_00", "scene0002_00"}));
  EXPECT_EQ(a.split, "train");
  const CadLabel& b = table.models.at("03001627_b");
  EXPECT_EQ(b.symmetry, Symmetry::kNone) << "a tie goes to the least symmetric label";
  EXPECT_EQ(b.conflicts, 1);
  EXPECT_EQ(b.split, "val");
  EXPECT_EQ(table.models.at("02747177_c").split, "test");
  EXPECT_EQ(table.models.at("02747177_c").symmetry, Symmetry::kRotateInf);
  EXPECT_EQ(table.models.at("02747177_d").split, "test");

  // Without scene lists: labels, no split.
  const CadLabelTable no_split = ReadCadLabels({data.per_scene, ""});
  EXPECT_EQ(no_split.models.at("04379243_a").split, "");
  EXPECT_EQ(no_split.scans_unlisted, 0);

  // A full_annotations.json and a single per-scene file give the same labels.
  const std::string full = data.dir.File("full_annotations.json");
  WriteFullAnnotations(full, ReadS2cFolder(data.per_scene));
  const CadLabelTable from_full = ReadCadLabels({full, data.meta});
  EXPECT_EQ(from_full.models.at("04379243_a").conflicts, 1);
  EXPECT_EQ(from_full.models.at("03001627_b").split, "val");
  const CadLabelTable one = ReadCadLabels({JoinPaths(data.per_scene, "scene0002_00.json"), ""});
  EXPECT_EQ(one.scans, 1);
  EXPECT_EQ(one.models.size(), 2u);
}

TEST(CadLabels, ApplyMarksUnannotatedModelsUnlabelled) {
  SyntheticAnnotations data;
  const CadLabelTable table = ReadCadLabels({data.per_scene, data.meta});
  std::vector<CadLibraryEntry> entries(3);
  entries[0].synset = "04379243";
  entries[0].model_id = "a";
  entries[1].synset = "03001627";
  entries[1].model_id = "b";
  entries[2].synset = "03001627";
  entries[2].model_id = "zz";  // In no annotation.
  for (CadLibraryEntry& e : entries) {
    e.split = "train";
    e.symmetry = Symmetry::kRotate4;
  }
  const CadLabelReport report = ApplyCadLabels(table, &entries);
  EXPECT_EQ(report.models, 3);
  EXPECT_EQ(report.labelled, 2);
  EXPECT_EQ(report.unlabelled, 1);
  EXPECT_EQ(report.appearances, 5);
  EXPECT_EQ(report.models_with_conflicts, 2);
  EXPECT_EQ(report.conflicting_appearances, 2);
  EXPECT_EQ(report.table_models_not_in_library, 2);
  EXPECT_TRUE(report.splits_set);
  EXPECT_EQ(report.split_counts.at("train"), 1);
  EXPECT_EQ(report.split_counts.at("val"), 1);
  EXPECT_EQ(report.split_counts.at("test"), 1);
  EXPECT_EQ(entries[0].symmetry, Symmetry::kRotate2);
  EXPECT_EQ(entries[0].split, "train");
  EXPECT_TRUE(entries[0].labelled);
  EXPECT_EQ(entries[1].symmetry, Symmetry::kNone);
  EXPECT_EQ(entries[1].split, "val");
  EXPECT_FALSE(entries[2].labelled);
  EXPECT_EQ(entries[2].split, "test");
  EXPECT_EQ(entries[2].symmetry, Symmetry::kNone);
  const std::string summary = report.Summary();
  EXPECT_NE(summary.find("2 of 3 library models labelled"), std::string::npos) << summary;
  EXPECT_NE(summary.find("2 models with 2 appearances"), std::string::npos) << summary;
}

TEST(CadLabels, IndexRoundTripAndOldIndexes) {
  ScopedTempDir root;
  WriteTestFile(root.File("03001627/m0/models/model_normalized.obj"), kTetrahedron);
  WriteTestFile(root.File("03001627/m1/models/model_normalized.obj"), kTetrahedron);
  // An index without the label fields (procedural, before they existed): labelled, 0 / 0.
  WriteTestFile(root.File("caoa_library.json"),
                "[{\"synset\": \"03001627\", \"model_id\": \"m0\", \"category\": \"chair\", "
                "\"variant\": \"v\", \"symmetry\": \"__SYM_ROTATE_UP_2\", \"split\": \"train\", "
                "\"bbox\": [0.5, 0.25, 0.5], \"center\": [0, 0.1, 0]}]");
  std::vector<CadLibraryEntry> entries = ListCadLibrary(root.path());
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_TRUE(entries[0].labelled);
  EXPECT_EQ(entries[0].appearances, 0);
  EXPECT_TRUE(entries[0].has_box);
  EXPECT_FLOAT_EQ(entries[0].bbox_half_extent.y(), 0.25f);

  CadLibraryEntry second = entries[0];
  second.model_id = "m1";
  second.split = "val";
  second.labelled = false;
  second.appearances = 7;
  second.conflicts = 2;
  entries.push_back(second);
  WriteCadLibraryIndex(root.path(), entries);
  const std::vector<CadLibraryEntry> read = ListCadLibrary(root.path());
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[1].split, "val");
  EXPECT_FALSE(read[1].labelled);
  EXPECT_EQ(read[1].appearances, 7);
  EXPECT_EQ(read[1].conflicts, 2);
  EXPECT_TRUE(read[0].labelled);
  // Defaults are not written: the first entry has the old keys only.
  const Json index = ReadJsonFile(root.File("caoa_library.json"));
  EXPECT_FALSE(index[0].contains("labelled"));
  EXPECT_FALSE(index[0].contains("appearances"));
  EXPECT_TRUE(index[1].contains("labelled"));
}

TEST(CadLabels, LabelCommandWritesAnIndexForAShapeNetTree) {
  SyntheticAnnotations data;
  ScopedTempDir library;
  WriteTestFile(library.File("04379243/a/models/model_normalized.obj"), kTetrahedron);
  WriteTestFile(library.File("03001627/zz/models/model_normalized.obj"), kTetrahedron);
  WriteTestFile(library.File("03001627/broken/models/model_normalized.obj"), "v 0 0 0\n");
  ASSERT_FALSE(ListCadLibrary(library.path())[0].labelled);
  LabelLibraryOptions options;
  options.library = library.path();
  options.labels = {data.per_scene, data.meta};
  const LabelLibraryResult result = LabelCadLibrary(options);
  EXPECT_TRUE(result.index_created);
  EXPECT_EQ(result.skipped.size(), 1u);
  EXPECT_EQ(result.report.labelled, 1);
  EXPECT_EQ(result.report.unlabelled, 1);
  std::map<std::string, CadLibraryEntry> by_key;
  for (const CadLibraryEntry& e : ListCadLibrary(library.path())) by_key[e.Key()] = e;
  ASSERT_EQ(by_key.size(), 2u);
  EXPECT_EQ(by_key.at("04379243_a").symmetry, Symmetry::kRotate2);
  EXPECT_EQ(by_key.at("04379243_a").split, "train");
  EXPECT_EQ(by_key.at("04379243_a").appearances, 3);
  EXPECT_EQ(by_key.at("04379243_a").category, "table");
  EXPECT_FALSE(by_key.at("03001627_zz").labelled);
  // A second run on the indexed library rewrites the same index.
  const std::string first = ReadFileToString(result.index_path);
  const LabelLibraryResult again = LabelCadLibrary(options);
  EXPECT_FALSE(again.index_created);
  EXPECT_EQ(ReadFileToString(result.index_path), first);
}

// Each malformed input is an InputError naming the file, and nothing is written.
TEST(CadLabels, MalformedInputsNameTheFile) {
  SyntheticAnnotations data;
  const auto expect_error = [](const CadLabelOptions& options, const std::string& file) {
    try {
      ReadCadLabels(options);
      ADD_FAILURE() << "accepted: " << file;
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find(file), std::string::npos) << error.what();
    }
  };
  expect_error({data.dir.File("missing"), ""}, data.dir.File("missing"));
  const std::string bad_json = JoinPaths(data.per_scene, "scene0005_00.json");
  WriteTestFile(bad_json, "{\"id_scan\": \"scene0005_00\", \"aligned_models\": [");
  expect_error({data.per_scene, data.meta}, bad_json);
  WriteTestFile(bad_json, ReadFileToString(JoinPaths(data.per_scene, "scene0004_00.json")));
  std::string text = ReadFileToString(bad_json);
  const size_t at = text.find("__SYM_ROTATE_UP_2");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 17, "__SYM_ROTATE_UP_3");
  WriteTestFile(bad_json, text);
  expect_error({data.per_scene, ""}, bad_json);
  expect_error({bad_json, ""}, bad_json);
  unlink(bad_json.c_str());

  const std::string val = JoinPaths(data.meta, "scannetv2_val.txt");
  WriteTestFile(val, "scene0002_00\nscene 0002\n");
  expect_error({data.per_scene, data.meta}, val);
  WriteTestFile(val, "scene0001_00\n");  // Also on the train list.
  expect_error({data.per_scene, data.meta}, val);
  unlink(val.c_str());
  expect_error({data.per_scene, data.meta}, val);
  expect_error({data.per_scene, data.dir.File("no_meta")}, data.dir.File("no_meta"));
  EXPECT_THROW(ReadCadLabels({"", data.meta}), InputError);
}

// The real annotation: 1,505 per-scene files, 14,218 appearances of 3,049 unique CAD models.
class RealCadLabels : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (RealDataDir().empty()) return;
    table_ = new CadLabelTable(ReadCadLabels(
        {RealDataDir() + "/s2c_completion/per_scene", RealDataDir() + "/scannet/meta"}));
  }
  static void TearDownTestSuite() {
    delete table_;
    table_ = nullptr;
  }
  static CadLabelTable* table_;
};
CadLabelTable* RealCadLabels::table_ = nullptr;

TEST_F(RealCadLabels, CountsOfTheReadme) {
  CAOA_REQUIRE_REAL_DATA();
  const CadLabelTable& table = *table_;
  EXPECT_EQ(table.scans, 1505);
  EXPECT_EQ(table.scans_unlisted, 0) << "every S2C scan is a train or val scan";
  EXPECT_EQ(table.models.size(), 3049u);
  int appearances = 0, conflicts = 0;
  std::array<int, 4> table_labels = {0, 0, 0, 0};
  std::map<std::string, int> splits;
  std::set<std::string> scenes;
  for (const auto& [key, label] : table.models) {
    appearances += label.appearances;
    conflicts += label.conflicts;
    ++splits[label.split];
    scenes.insert(label.scenes.begin(), label.scenes.end());
    if (key.rfind("04379243_", 0) == 0) {
      for (int k = 0; k < 4; ++k) table_labels[k] += label.label_counts[k];
    }
  }
  EXPECT_EQ(appearances, 14218);
  EXPECT_EQ(scenes.size(), 1505u);
  // README: tables 2-fold 1250, 4-fold 410, inf 136 of 2615 appearances.
  EXPECT_EQ(table_labels[1], 1250);
  EXPECT_EQ(table_labels[2], 410);
  EXPECT_EQ(table_labels[3], 136);
  EXPECT_EQ(table_labels[0] + table_labels[1] + table_labels[2] + table_labels[3], 2615);
  // Measured on these files: every model carries one label in all its appearances.
  EXPECT_EQ(conflicts, 0);
  // 1,193 train and 312 val scans: 2,674 models appear in a train scan, 375 only in val scans.
  EXPECT_EQ(splits["train"], 2674);
  EXPECT_EQ(splits["val"], 375);
  EXPECT_EQ(splits.count("test"), 0u);
}

TEST_F(RealCadLabels, AppearancesMatchCadAppearancesJson) {
  CAOA_REQUIRE_REAL_DATA();
  const CadAppearances appearances =
      ReadCadAppearances(RealDataDir() + "/scan2cad/cad_appearances.json");
  std::map<std::string, int> counts;
  std::map<std::string, std::set<std::string>> scenes;
  for (const auto& [scan, models] : appearances) {
    for (const auto& [key, count] : models) {
      counts[key] += count;
      scenes[key].insert(scan);
    }
  }
  ASSERT_EQ(counts.size(), table_->models.size());
  for (const auto& [key, label] : table_->models) {
    EXPECT_EQ(counts[key], label.appearances) << key;
    EXPECT_EQ(scenes[key], label.scenes) << key;
  }
}

// The 48 real meshes (shapenet/ and shapenet_extra/) as one ShapeNet tree: all are annotated.
TEST_F(RealCadLabels, RealMeshesAreAllLabelled) {
  CAOA_REQUIRE_REAL_DATA();
  ScopedTempDir library;
  int linked = 0;
  for (const char* part : {"shapenet", "shapenet_extra"}) {
    for (const std::string& synset : ListDirectories(RealDataDir() + "/" + part)) {
      for (const std::string& model : ListDirectories(synset)) {
        const std::string dir = JoinPaths(library.path(), Basename(synset));
        CreateDirectories(dir);
        ASSERT_EQ(symlink(model.c_str(), JoinPaths(dir, Basename(model)).c_str()), 0) << model;
        ++linked;
      }
    }
  }
  ASSERT_EQ(linked, 48);
  std::vector<CadLibraryEntry> entries = ListCadLibrary(library.path());
  ASSERT_EQ(entries.size(), 48u);
  const CadLabelReport report = ApplyCadLabels(*table_, &entries);
  EXPECT_EQ(report.labelled, 48);
  EXPECT_EQ(report.unlabelled, 0);
  EXPECT_EQ(report.table_models_not_in_library, 3049 - 48);
  // Measured: every one of them appears in a train scan.
  EXPECT_EQ(report.labelled_splits.at("train"), 48);
  EXPECT_EQ(report.labelled_splits.count("val"), 0u);
}

}  // namespace
}  // namespace caoa
