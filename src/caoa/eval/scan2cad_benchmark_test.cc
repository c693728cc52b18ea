#include "caoa/eval/scan2cad_benchmark.h"

#include <gtest/gtest.h>

#include "caoa/io/prediction_csv.h"
#include "caoa/testing/testing.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

AlignedModel MakeModel(const std::string& synset, const std::string& id, Symmetry sym, Rng* rng) {
  AlignedModel model;
  model.catid_cad = synset;
  model.id_cad = id;
  model.sym = sym;
  const Eigen::Quaterniond up_rotation = RotationAboutY(rng->Uniform(0, 2 * M_PI));
  model.world_from_cad =
      Pose9(Eigen::Vector3d(rng->Uniform(-2, 2), rng->Uniform(0, 1), rng->Uniform(-2, 2)),
            up_rotation, Eigen::Vector3d(rng->Uniform(0.4, 1.5), rng->Uniform(0.4, 1.5),
                                         rng->Uniform(0.4, 1.5)));
  model.bbox = Eigen::Vector3d(0.3, 0.4, 0.25);
  model.center = Eigen::Vector3d(rng->Uniform(-0.05, 0.05), rng->Uniform(-0.1, 0.1), 0.02);
  return model;
}

// A scan with a world_from_scan like ScanNet's (Z up -> Y up) and models of several classes.
ScanAnnotation MakeScan(const std::string& id, uint64_t seed) {
  Rng rng(seed);
  ScanAnnotation scan;
  scan.id_scan = id;
  scan.world_from_scan = Pose9::FromWxyz(Eigen::Vector3d(-4.2, -1.5, 4.4),
                                         {-M_SQRT1_2, M_SQRT1_2, 0, 0}, Eigen::Vector3d::Ones());
  scan.aligned_models = {
      MakeModel("03001627", "chair_a", Symmetry::kNone, &rng),
      MakeModel("03001627", "chair_a", Symmetry::kNone, &rng),
      MakeModel("04379243", "table_square", Symmetry::kRotate4, &rng),
      MakeModel("02747177", "bin_round", Symmetry::kRotateInf, &rng),
      MakeModel("02818832", "bed", Symmetry::kNone, &rng),  // "other".
      MakeModel("04256520", "sofa", Symmetry::kRotate2, &rng),
  };
  return scan;
}

std::map<std::string, std::vector<PredictionRow>> GtPredictions(
    const std::vector<ScanAnnotation>& scans) {
  std::map<std::string, std::vector<PredictionRow>> predictions;
  for (const ScanAnnotation& scan : scans) predictions[scan.id_scan] = GroundTruthAsPredictions(scan);
  return predictions;
}

TEST(Benchmark, GroundTruthScoresOneHundredPercent) {
  const std::vector<ScanAnnotation> scans = {MakeScan("scene0001_00", 1), MakeScan("scene0002_00", 2)};
  const BenchmarkResult result =
      EvaluateBenchmark(scans, AppearancesFromAnnotations(scans), GtPredictions(scans));
  EXPECT_EQ(result.Total(), 12);
  EXPECT_EQ(result.Aligned(), 12);
  EXPECT_DOUBLE_EQ(result.InstanceAverage(), 1.0);
  EXPECT_DOUBLE_EQ(result.ClassAverage(), 1.0);
  EXPECT_EQ(result.per_class.at(BenchmarkClass::kOther).total, 2);
  EXPECT_EQ(result.num_predictions_skipped, 0);
}

TEST(Benchmark, OnlyScansWithPredictionsCount) {
  const std::vector<ScanAnnotation> scans = {MakeScan("scene0001_00", 1), MakeScan("scene0002_00", 2)};
  auto predictions = GtPredictions(scans);
  predictions.erase("scene0002_00");
  const BenchmarkResult result = EvaluateBenchmark(scans, AppearancesFromAnnotations(scans), predictions);
  EXPECT_EQ(result.NumScans(), 1);
  EXPECT_EQ(result.Total(), 6);
  EXPECT_DOUBLE_EQ(result.InstanceAverage(), 1.0);
}

// Applies a perturbation to prediction `index` and returns which GT models end up aligned.
std::vector<bool> AlignedAfter(const std::function<void(Pose9*)>& perturb, int index) {
  const std::vector<ScanAnnotation> scans = {MakeScan("scene0001_00", 7)};
  auto predictions = GtPredictions(scans);
  perturb(&predictions["scene0001_00"][index].pose);
  const BenchmarkResult result =
      EvaluateBenchmark(scans, AppearancesFromAnnotations(scans), predictions);
  std::vector<bool> aligned;
  for (const GroundTruthOutcome& outcome : result.outcomes) aligned.push_back(outcome.aligned);
  return aligned;
}

std::vector<bool> AllButOne(int index) {
  std::vector<bool> expected(6, true);
  expected[index] = false;
  return expected;
}

TEST(Benchmark, TranslationThreshold) {
  const Eigen::Vector3d direction = Eigen::Vector3d(1, 2, -0.5).normalized();
  EXPECT_EQ(AlignedAfter([&](Pose9* p) { p->translation += 0.199 * direction; }, 4),
            std::vector<bool>(6, true));
  EXPECT_EQ(AlignedAfter([&](Pose9* p) { p->translation += 0.201 * direction; }, 4), AllButOne(4));
}

TEST(Benchmark, RotationThreshold) {
  // About the scan's X axis: no symmetry can absorb it.
  auto rotate = [](double degrees) {
    return [degrees](Pose9* p) {
      p->rotation = Eigen::Quaterniond(Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d::UnitX())) *
                    p->rotation;
    };
  };
  EXPECT_EQ(AlignedAfter(rotate(19.9), 0), std::vector<bool>(6, true));
  // Chair 0 fails; its twin chair_a (GT 1) cannot take it either: it is elsewhere.
  EXPECT_EQ(AlignedAfter(rotate(20.1), 0), AllButOne(0));
}

TEST(Benchmark, ScaleThreshold) {
  EXPECT_EQ(AlignedAfter([](Pose9* p) { p->scale *= 1.199; }, 5), std::vector<bool>(6, true));
  EXPECT_EQ(AlignedAfter([](Pose9* p) { p->scale *= 1.201; }, 5), AllButOne(5));
  // The mean of the per-axis ratios counts: +30% on one axis, -30% on another averages out.
  EXPECT_EQ(AlignedAfter([](Pose9* p) { p->scale.x() *= 1.3; p->scale.y() *= 0.7; }, 5),
            std::vector<bool>(6, true));
}

// A rotation of the CAD about its own up axis (right-multiplied).
std::function<void(Pose9*)> TurnAboutCadUp(double degrees) {
  return [degrees](Pose9* p) { p->rotation = p->rotation * RotationAboutY(degrees * M_PI / 180); };
}

TEST(Benchmark, SymmetryLabels) {
  // GT 2 is a 4-fold table: 90 degrees is fine, 45 is not.
  EXPECT_EQ(AlignedAfter(TurnAboutCadUp(90), 2), std::vector<bool>(6, true));
  EXPECT_EQ(AlignedAfter(TurnAboutCadUp(180), 2), std::vector<bool>(6, true));
  EXPECT_EQ(AlignedAfter(TurnAboutCadUp(45), 2), AllButOne(2));
  // GT 5 is 2-fold: 180 is fine, 90 is not.
  EXPECT_EQ(AlignedAfter(TurnAboutCadUp(180), 5), std::vector<bool>(6, true));
  EXPECT_EQ(AlignedAfter(TurnAboutCadUp(90), 5), AllButOne(5));
  // GT 3 is rotationally symmetric (36 copies, 10 degrees apart): any angle is within 5 degrees.
  EXPECT_EQ(AlignedAfter(TurnAboutCadUp(137), 3), std::vector<bool>(6, true));
  // GT 4 has no symmetry.
  EXPECT_EQ(AlignedAfter(TurnAboutCadUp(180), 4), AllButOne(4));
}

TEST(Benchmark, SquareTableRotatedNinetyDegreesNeedsItsFourFoldLabel) {
  for (Symmetry label : {Symmetry::kRotate4, Symmetry::kRotate2, Symmetry::kNone}) {
    std::vector<ScanAnnotation> scans = {MakeScan("scene0001_00", 7)};
    scans[0].aligned_models[2].sym = label;
    auto predictions = GtPredictions(scans);
    TurnAboutCadUp(90)(&predictions["scene0001_00"][2].pose);
    const BenchmarkResult result =
        EvaluateBenchmark(scans, AppearancesFromAnnotations(scans), predictions);
    EXPECT_EQ(result.outcomes[2].aligned, label == Symmetry::kRotate4) << SymmetryLabel(label);
  }
}

TEST(Benchmark, PredictionsOutsideTheAppearancesAreIgnored) {
  const std::vector<ScanAnnotation> scans = {MakeScan("scene0001_00", 3)};
  auto predictions = GtPredictions(scans);
  CadAppearances appearances = AppearancesFromAnnotations(scans);
  appearances["scene0001_00"].erase("04379243_table_square");
  const BenchmarkResult result = EvaluateBenchmark(scans, appearances, predictions);
  EXPECT_FALSE(result.outcomes[2].aligned);
  EXPECT_EQ(result.Aligned(), 5);
  EXPECT_EQ(result.num_predictions_skipped, 1);
  // A CAD model of the right class that is not among the scan's models is ignored too.
  predictions["scene0001_00"][0].id_cad = "chair_never_annotated";
  const BenchmarkResult other = EvaluateBenchmark(scans, AppearancesFromAnnotations(scans), predictions);
  EXPECT_FALSE(other.outcomes[0].aligned);
}

TEST(Benchmark, AppearanceCountLimitsDuplicates) {
  const std::vector<ScanAnnotation> scans = {MakeScan("scene0001_00", 3)};
  auto predictions = GtPredictions(scans);
  auto& rows = predictions["scene0001_00"];
  // Three predictions of chair_a, which appears twice: the third (a copy of the first, now
  // placed on GT 1) is skipped, so GT 1 stays unmatched when the first two both target GT 0.
  const PredictionRow first = rows[0];
  rows[1] = first;
  rows.push_back(rows[0]);
  const BenchmarkResult result = EvaluateBenchmark(scans, AppearancesFromAnnotations(scans), predictions);
  EXPECT_TRUE(result.outcomes[0].aligned);
  EXPECT_FALSE(result.outcomes[1].aligned);
  EXPECT_EQ(result.num_predictions_skipped, 1);
}

TEST(Benchmark, EachGroundTruthMatchesOnceFirstInFileOrder) {
  const std::vector<ScanAnnotation> scans = {MakeScan("scene0001_00", 3)};
  auto predictions = GtPredictions(scans);
  auto& rows = predictions["scene0001_00"];
  std::swap(rows[0], rows[1]);  // Order of predictions does not matter for distinct poses.
  const BenchmarkResult result = EvaluateBenchmark(scans, AppearancesFromAnnotations(scans), predictions);
  EXPECT_EQ(result.Aligned(), 6);
  EXPECT_EQ(result.outcomes[0].prediction_index, 1);
  EXPECT_EQ(result.outcomes[1].prediction_index, 0);
}

TEST(Benchmark, ClassAndInstanceAverages) {
  const std::vector<ScanAnnotation> scans = {MakeScan("scene0001_00", 7)};
  auto predictions = GtPredictions(scans);
  predictions["scene0001_00"][0].pose.translation.x() += 1.0;  // One of two chairs fails.
  const BenchmarkResult result = EvaluateBenchmark(scans, AppearancesFromAnnotations(scans), predictions);
  EXPECT_NEAR(result.InstanceAverage(), 5.0 / 6.0, 1e-12);
  // Classes: chair 1/2, table, trashbin, other, sofa 1 -> (0.5 + 4) / 5.
  EXPECT_NEAR(result.ClassAverage(), 4.5 / 5.0, 1e-12);
  const std::string table = FormatBenchmarkTable({{"test", result}}, TableLayout::kPaper);
  EXPECT_NE(table.find("| bath |"), std::string::npos);
  EXPECT_NE(table.find("| 90.00 | 83.33 |"), std::string::npos) << table;
  EXPECT_NE(BenchmarkResultToJson(result, BenchmarkOptions()).find("\"instance_average\""),
            std::string::npos);
}

TEST(Benchmark, RealAnnotationRoundTripsThroughCsvAtFullScore) {
  CAOA_REQUIRE_REAL_DATA();
  ScopedTempDir dir;
  const std::string folder = RealDataDir() + "/s2c_completion/per_scene/";
  std::vector<ScanAnnotation> scans;
  for (const char* scene : {"scene0000_00", "scene0209_01", "scene0430_00"}) {
    scans.push_back(ReadS2cScene(folder + "s2c_v2_completion_" + scene + ".json"));
    WritePredictionCsv(dir.File(scans.back().id_scan + ".csv"), GroundTruthAsPredictions(scans.back()));
  }
  const BenchmarkResult result = EvaluateBenchmark(scans, AppearancesFromAnnotations(scans),
                                                   ReadPredictionFolder(dir.path()));
  EXPECT_EQ(result.NumScans(), 3);
  EXPECT_EQ(result.Total(), 27 + 10 + 25);
  EXPECT_EQ(result.Aligned(), result.Total());
}

}  // namespace
}  // namespace caoa
