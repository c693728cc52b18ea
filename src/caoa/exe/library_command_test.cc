// `caoa library label` and the `--annotations` / `--scannet-meta` options of `caoa train sem` on a
// small ShapeNet tree without index (as real ShapeNet is), run in this process.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "caoa/dataset/storage.h"
#include "caoa/exe/cli_in_process_test.h"
#include "caoa/exe/commands.h"
#include "caoa/io/cad_library.h"
#include "caoa/io/scan2cad.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

// Four table-like boxes of different proportions (two symmetric), a ShapeNet tree without index,
// S2C per-scene files of a train and a val scene, and the ScanNet lists.
class LibraryCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::vector<std::pair<std::string, Symmetry>> models = {{"t0", Symmetry::kRotate2},
                                                                  {"t1", Symmetry::kNone},
                                                                  {"t2", Symmetry::kRotate4},
                                                                  {"t3", Symmetry::kNone},
                                                                  {"t4", Symmetry::kNone}};
    ScanAnnotation train, val;
    train.id_scan = "scene0001_00";
    val.id_scan = "scene0002_00";
    for (size_t i = 0; i < models.size(); ++i) {
      const float x = 0.2f + 0.1f * i, y = 0.3f, z = 0.5f - 0.05f * i;
      std::string obj;
      for (int k = 0; k < 8; ++k) {
        obj += StrCat("v ", (k & 1) ? x : -x, " ", (k & 2) ? y : -y, " ", (k & 4) ? z : -z, "\n");
      }
      obj +=
          "f 1 2 4\nf 1 4 3\nf 5 8 6\nf 5 7 8\nf 1 5 6\nf 1 6 2\nf 3 4 8\nf 3 8 7\n"
          "f 1 3 7\nf 1 7 5\nf 2 6 8\nf 2 8 4\n";
      const std::string& id = models[i].first;
      AlignedModel model;
      model.catid_cad = "04379243";
      model.id_cad = id;
      model.sym = models[i].second;
      (i < 2 ? train : val).aligned_models.push_back(model);
      if (id == "t4") continue;  // In the annotation, not in the library.
      WriteTestFile(dir_.File("library/04379243/" + id + "/models/model_normalized.obj"), obj);
    }
    // An unannotated model.
    WriteTestFile(dir_.File("library/03001627/c0/models/model_normalized.obj"),
                  "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
    CreateDirectories(dir_.File("per_scene"));
    WriteS2cScene(dir_.File("per_scene/scene0001_00.json"), train);
    WriteS2cScene(dir_.File("per_scene/scene0002_00.json"), val);
    WriteTestFile(dir_.File("meta/scannetv2_train.txt"), "scene0001_00\n");
    WriteTestFile(dir_.File("meta/scannetv2_val.txt"), "scene0002_00\n");
    labels_ = " --annotations " + dir_.File("per_scene") + " --scannet-meta " + dir_.File("meta");
  }
  ScopedTempDir dir_;
  std::string labels_;
};

TEST_F(LibraryCommand, TrainSemOnARealStyleTree) {
  const std::string sem = " --epochs 1 --batch-size 2 --cad-points 64 --threads 1 --out ";
  // Without labels every model of a ShapeNet tree is unlabelled: a usage error, not a crash.
  const CommandResult unlabelled =
      RunCaoaInProcess("train sem --library " + dir_.File("library") + sem + dir_.File("sem0"));
  EXPECT_EQ(unlabelled.exit_code, 2);
  const CommandResult run = RunCaoaInProcess("train sem --library " + dir_.File("library") +
                                             labels_ + sem + dir_.File("sem1"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "CAD labels: 4 of 5 library models labelled")) << run.output;
  EXPECT_TRUE(Contains(run.output,
                       "SEM: 2 labelled train models, 2 labelled held-out models, "
                       "1 unlabelled left out"))
      << run.output;
  EXPECT_TRUE(Contains(run.output, "SEM on 2 held-out models")) << run.output;
}

TEST_F(LibraryCommand, LabelWritesTheIndexOnce) {
  const CommandResult usage = RunCaoaInProcess("library label --library " + dir_.File("library"));
  EXPECT_EQ(usage.exit_code, 2);
  const CommandResult missing = RunCaoaInProcess("library label --library " + dir_.File("library") +
                                                 " --annotations " + dir_.File("nothing"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_FALSE(FileExists(CadLibraryIndexPath(dir_.File("library"))));
  const CommandResult run =
      RunCaoaInProcess("library label --library " + dir_.File("library") + labels_);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "1 annotated models are not in the library")) << run.output;
  EXPECT_TRUE(Contains(run.output, "wrote " + CadLibraryIndexPath(dir_.File("library"))))
      << run.output;
  int val = 0, unlabelled = 0;
  for (const CadLibraryEntry& e : ListCadLibrary(dir_.File("library"))) {
    val += e.split == "val";
    unlabelled += !e.labelled;
    if (e.model_id == "t2") EXPECT_EQ(e.symmetry, Symmetry::kRotate4);
  }
  EXPECT_EQ(val, 2);
  EXPECT_EQ(unlabelled, 1);
  // The labelled index trains SEM without the options.
  const CommandResult sem = RunCaoaInProcess(
      "train sem --library " + dir_.File("library") +
      " --epochs 1 --batch-size 2 --cad-points 64 --threads 1 --out " + dir_.File("sem"));
  ASSERT_EQ(sem.exit_code, 0) << sem.output;
  EXPECT_TRUE(Contains(sem.output, "SEM on 2 held-out models")) << sem.output;
}

// An SN-Indoor dataset of the labelled tree: train models give train samples, the val models and
// the unlabelled one test samples.
TEST_F(LibraryCommand, SyntheticDatasetSplitsByTheLabels) {
  const CommandResult run = RunCaoaInProcess("dataset sn-indoor --cad " + dir_.File("library") +
                                             labels_ + " --views 1 --out " + dir_.File("datasets"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "CAD labels: 4 of 5 library models labelled")) << run.output;
  const DatasetReader reader = DatasetReader::Open(dir_.File("datasets"), "snindoor");
  ASSERT_GT(reader.size(), 0u);
  for (size_t i = 0; i < reader.size(); ++i) {
    const SampleEntry& entry = reader.entry(i);
    const bool train = entry.id_cad == "t0" || entry.id_cad == "t1";
    EXPECT_EQ(entry.split, train ? "train" : "test") << entry.id_cad;
  }
  EXPECT_FALSE(reader.IndicesOfSplit("train").empty());
  EXPECT_FALSE(reader.IndicesOfSplit("test").empty());
}

}  // namespace
}  // namespace caoa
