// `caoa benchmark-scan` on the real scene0000_00 (../shared/data/real; skipped when absent): the
// scoring of a per-object table against the real S2C annotation (its ground truth, then two
// perturbed predictions), the whole job with a three-model library of real ShapeNet meshes and the
// shipped weights, and its refusals of malformed input.
#include "caoa/pipeline/scan_benchmark.h"

#include <gtest/gtest.h>

#include <cmath>

#include "caoa/io/json.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/shipped_models.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

std::string Real(const std::string& path) { return JoinPaths(RealDataDir(), path); }
const char* kAnnotation = "s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json";

// The three of scene0000_00's 27 annotated models whose meshes are among the 48 real ones.
const char* kCoveredModels[] = {"shapenet_extra/02933112/225905a8841620d7f6fe1e625c287cfa",
                                "shapenet_extra/04379243/843713faa2ee00cba5d9ad16964840ab",
                                "shapenet_extra/03001627/95d082c78ea0b1befe52ffd0e748a1ab"};

// A library folder of symbolic links to real meshes (nothing is copied).
std::string MakeLinkedLibrary(const ScopedTempDir& dir) {
  const std::string root = dir.File("library");
  for (const char* model : kCoveredModels) {
    const std::string relative = std::string(model).substr(std::string("shapenet_extra/").size());
    CreateDirectories(JoinPaths(root, Dirname(relative)));
    EXPECT_EQ(RunShellCommand("ln -s '" + Real(model) + "' '" + JoinPaths(root, relative) + "'")
                  .exit_code,
              0);
  }
  return root;
}

struct Fixture {
  ScanNetScene scene;
  ScanAnnotation annotation;
  ScanObjects objects;
  SceneAlignment alignment;
  std::vector<PredictionRow> rows;
};

// Predictions equal to the ground truth, one per annotated model, each on the GT mask of its
// instance (models without an id: no mask).
Fixture GroundTruthFixture(const ScopedTempDir& dir) {
  Fixture f;
  f.scene = ReadScanInput(Real("scannet/scene0000_00"));
  f.annotation = ReadS2cScene(Real(kAnnotation));
  f.objects = ObjectsFromAggregation(f.scene.instances);
  f.rows = GroundTruthAsPredictions(f.annotation);
  for (const AlignedModel& model : f.annotation.aligned_models) {
    ObjectAlignment object;
    const ScanInstance* instance = f.scene.instances.FindByNostuffIndex(model.scannet_instance_id);
    object.instance_id = instance != nullptr ? instance->object_id : -1000;
    object.catid_cad = model.catid_cad;
    object.id_cad = model.id_cad;
    f.alignment.objects.push_back(object);
  }
  // Through the file, as the job reads its predictions.
  WritePredictionCsv(dir.File("scene0000_00.csv"), f.rows);
  f.rows = ReadPredictionRows(dir.File("scene0000_00.csv"));
  return f;
}

TEST(ScanBenchmark, RealGroundTruthScoresEveryObject) {
  CAOA_REQUIRE_REAL_DATA();
  ScopedTempDir dir;
  const Fixture f = GroundTruthFixture(dir);
  CadPool library(MakeLinkedLibrary(dir));
  const ScanBenchmarkScore score =
      ScoreScanBenchmark(f.scene, f.annotation, AppearancesFromAnnotations({f.annotation}), f.rows,
                         f.alignment, f.objects, library);
  ASSERT_EQ(score.objects.size(), 27u);
  EXPECT_EQ(score.Aligned(), 27);
  EXPECT_TRUE(score.unattributed_rows.empty());
  int by_id = 0;
  for (const ScanObjectScore& o : score.objects) {
    EXPECT_TRUE(o.aligned && o.same_model && o.scored) << o.model_index;
    EXPECT_EQ(o.prediction_rule, PredictionRule::kBenchmark);
    EXPECT_LT(o.errors.translation_m, 1e-6);
    EXPECT_LT(o.errors.rotation_deg, 0.01);
    EXPECT_LT(o.errors.scale_percent, 1e-4);
    if (o.instance_rule == TruthInstanceRule::kInstanceId) {
      ++by_id;
      EXPECT_DOUBLE_EQ(o.mask_iou, 1.0) << o.model_index;
      EXPECT_EQ(o.mask_instance_id, o.instance_object_id);
    }
  }
  EXPECT_EQ(by_id, 21);  // The README: 21 of the 27 carry a scannet_instance_id.
  // The README's check of the id rule: the trash can, couch and tv get segGroups so labelled.
  EXPECT_EQ(score.objects[0].instance_label, "trashcan");
  EXPECT_EQ(score.objects[2].instance_label, "couch");
  EXPECT_EQ(score.objects[24].instance_label, "tv");
  // The table and the JSON say the same.
  const std::string markdown = ScanBenchmarkMarkdown(score, "scene0000_00");
  EXPECT_NE(markdown.find("**27 of 27**"), std::string::npos) << markdown;
  const Json json = ScanBenchmarkJson(score);
  EXPECT_EQ(json["aligned"], 27);
  EXPECT_EQ(json["objects"].size(), 27u);
}

TEST(ScanBenchmark, RealPerturbedPredictionsFailTheirTest) {
  CAOA_REQUIRE_REAL_DATA();
  ScopedTempDir dir;
  Fixture f = GroundTruthFixture(dir);
  // Model 2 (the couch, no symmetry) moved by 25 cm; model 11 (a chair, 4-fold) turned by 90
  // degrees about up (still aligned), model 9 (a table without symmetry) by 180 degrees.
  ASSERT_EQ(f.annotation.aligned_models[2].sym, Symmetry::kNone);
  ASSERT_EQ(f.annotation.aligned_models[11].sym, Symmetry::kRotate4);
  ASSERT_EQ(f.annotation.aligned_models[9].sym, Symmetry::kNone);
  std::vector<PredictionRow> rows = GroundTruthAsPredictions(f.annotation);
  rows[2].pose.translation.x() += 0.25;
  // Turns about the CAD frame's up axis (+Y), as the benchmark's symmetries turn.
  const Eigen::Quaterniond quarter(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  const Eigen::Quaterniond half(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()));
  rows[11].pose.rotation = rows[11].pose.rotation * quarter;
  rows[9].pose.rotation = rows[9].pose.rotation * half;
  WritePredictionCsv(dir.File("p.csv"), rows);
  CadPool library(MakeLinkedLibrary(dir));
  const ScanBenchmarkScore score =
      ScoreScanBenchmark(f.scene, f.annotation, AppearancesFromAnnotations({f.annotation}),
                         ReadPredictionRows(dir.File("p.csv")), f.alignment, f.objects, library);
  EXPECT_EQ(score.Aligned(), 25);
  const ScanObjectScore& couch = score.objects[2];
  EXPECT_FALSE(couch.aligned);
  EXPECT_EQ(couch.prediction_rule, PredictionRule::kMask);  // Tied through its GT mask.
  EXPECT_EQ(couch.prediction_row, 2);
  EXPECT_NEAR(couch.errors.translation_m, 0.25, 1e-6);
  EXPECT_FALSE(couch.translation_ok);
  EXPECT_TRUE(couch.rotation_ok && couch.scale_ok);
  EXPECT_TRUE(score.objects[11].aligned);
  EXPECT_LT(score.objects[11].errors.rotation_deg, 0.01);
  const ScanObjectScore& table = score.objects[9];
  EXPECT_FALSE(table.aligned);
  EXPECT_NEAR(table.errors.rotation_deg, 180.0, 0.01);
  EXPECT_TRUE(table.translation_ok && !table.rotation_ok && table.scale_ok);
  const std::string markdown = ScanBenchmarkMarkdown(score, "perturbed");
  EXPECT_NE(markdown.find("**25 of 27**"), std::string::npos);
  EXPECT_NE(markdown.find("**180.0**"), std::string::npos);
  EXPECT_NE(markdown.find("**0.250**"), std::string::npos);
}

TEST(ScanBenchmark, RealJobWritesConsistentOutputs) {
  CAOA_REQUIRE_REAL_DATA();
  ScopedTempDir dir;
  ScanBenchmarkOptions options;
  options.scan = Real("scannet/scene0000_00");
  options.annotation = Real(kAnnotation);
  options.library = MakeLinkedLibrary(dir);
  options.cad_appearances = Real(kAnnotation);
  options.models_dir = DefaultModelsDir();
  options.aligner.num_threads = 1;
  options.out_dir = dir.File("out");
  const ScanBenchmarkReport report = RunScanBenchmarkJob(options);
  EXPECT_EQ(report.ground_truth_aligned, 27);
  for (const std::string& path :
       {report.table_path, report.json_path, report.render_path, report.ground_truth_render_path,
        report.predictions_csv, report.ground_truth_csv}) {
    EXPECT_TRUE(FileExists(path)) << path;
  }
  // `caoa eval` on the prediction folder gives the job's count.
  const ScanAnnotation annotation = ReadS2cScene(options.annotation);
  const BenchmarkResult eval =
      EvaluateBenchmark({annotation}, AppearancesFromAnnotations({annotation}),
                        ReadPredictionFolder(Dirname(report.predictions_csv)));
  EXPECT_EQ(eval.Aligned(), report.score.Aligned());
  const Json json = ReadJsonFile(report.json_path);
  EXPECT_EQ(json["aligned"], report.score.Aligned());
  EXPECT_EQ(json["total"], 27);
  EXPECT_EQ(json["retrieval"], "cad_appearances");
  ASSERT_EQ(json["objects"].size(), 27u);
  const std::vector<PredictionRow> rows = ReadPredictionCsv(report.predictions_csv);
  int with_prediction = 0, aligned = 0;
  for (const Json& o : json["objects"]) {
    aligned += o["aligned"].get<bool>();
    if (o["prediction_row"].get<int>() < 0) continue;
    ++with_prediction;
    const PredictionRow& row = rows.at(o["prediction_row"].get<int>());
    EXPECT_EQ(o["retrieved_model"], row.catid_cad + "_" + row.id_cad);
    // The benchmark's rule: a counted row of the model's synset within all three thresholds.
    const std::string annotated = o["annotated_model"], retrieved = o["retrieved_model"];
    EXPECT_EQ(o["aligned"].get<bool>(),
              o["counted"].get<bool>() && o["translation_ok"].get<bool>() &&
                  o["rotation_ok"].get<bool>() && o["scale_ok"].get<bool>() &&
                  annotated.substr(0, 8) == retrieved.substr(0, 8))
        << o.dump();
  }
  EXPECT_EQ(aligned, report.score.Aligned());
  EXPECT_GE(with_prediction, 3);  // At least the three covered models' objects.
  EXPECT_EQ(rows.size(), with_prediction + json["unattributed_rows"].size());
  const std::string markdown = ReadFileToString(report.table_path);
  EXPECT_NE(markdown.find(StrCat("**", report.score.Aligned(), " of 27**")), std::string::npos);
}

TEST(ScanBenchmark, RealMalformedInputIsAnInputError) {
  CAOA_REQUIRE_REAL_DATA();
  ScopedTempDir dir;
  ScanBenchmarkOptions base;
  base.scan = Real("scannet/scene0000_00");
  base.annotation = Real(kAnnotation);
  base.library = MakeLinkedLibrary(dir);
  base.models_dir = DefaultModelsDir();
  base.out_dir = dir.File("out");
  const auto expect_input_error = [&](const ScanBenchmarkOptions& options,
                                      const std::string& what) {
    try {
      RunScanBenchmarkJob(options);
      ADD_FAILURE() << "no InputError for " << what;
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find(what), std::string::npos) << error.what();
    }
  };
  ScanBenchmarkOptions other = base;  // The annotation of another scan.
  other.annotation = Real("s2c_completion/per_scene/s2c_v2_completion_scene0000_01.json");
  expect_input_error(other, "annotates scan scene0000_01, not scene0000_00");
  ScanBenchmarkOptions truncated = base;
  const std::string text = ReadFileToString(Real(kAnnotation));
  WriteTestFile(dir.File("truncated.json"), text.substr(0, text.size() / 2));
  truncated.annotation = dir.File("truncated.json");
  expect_input_error(truncated, "truncated.json");
  ScanBenchmarkOptions no_scan = base;
  WriteTestFile(dir.File("appearances.json"), "{\"scene0001_00\": {\"03001627_x\": 1}}");
  no_scan.cad_appearances = dir.File("appearances.json");
  expect_input_error(no_scan, "has no models of scan scene0000_00");
  ScanBenchmarkOptions no_library = base;
  no_library.library = dir.File("nowhere");
  expect_input_error(no_library, "CAD library folder not found");
  EXPECT_THROW(ParseScanBenchmarkMasks("predicted"), InputError);
  // Nothing was written by the refused runs.
  EXPECT_FALSE(FileExists(JoinPaths(base.out_dir, "objects.json")));
}

}  // namespace
}  // namespace caoa
