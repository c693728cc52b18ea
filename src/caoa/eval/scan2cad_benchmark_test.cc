#include "caoa/eval/scan2cad_benchmark.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "caoa/io/prediction_csv.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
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


// ---- The public script's reading of the CSV rows --------------------------------------------

std::string Num(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

// Ground-truth rows of a scan as CSV fields, to be altered by the tests below.
std::vector<std::vector<std::string>> GtFields(const ScanAnnotation& scan) {
  std::vector<std::vector<std::string>> rows;
  for (const PredictionRow& row : GroundTruthAsPredictions(scan)) {
    const Pose9& p = row.pose;
    const auto q = p.RotationWxyz();
    rows.push_back({row.catid_cad, row.id_cad, Num(p.translation.x()), Num(p.translation.y()),
                    Num(p.translation.z()), Num(q[0]), Num(q[1]), Num(q[2]), Num(q[3]),
                    Num(p.scale.x()), Num(p.scale.y()), Num(p.scale.z())});
  }
  return rows;
}

std::string Csv(const std::vector<std::vector<std::string>>& rows, bool header,
                bool quoted = false) {
  std::string text = header ? "catid_cad,id_cad,tx,ty,tz,qw,qx,qy,qz,sx,sy,sz\n" : "";
  for (const auto& row : rows) {
    for (size_t i = 0; i < row.size(); ++i) {
      text += (i ? "," : "") + (quoted ? "\"" + row[i] + "\"" : row[i]);
    }
    text += "\n";
  }
  return text;
}

// Scores CSV text as the predictions of `scan` (appearances derived from it), through the file
// reader.
BenchmarkResult ScoreCsv(const ScanAnnotation& scan, const std::string& text,
                         const BenchmarkOptions& options = BenchmarkOptions()) {
  ScopedTempDir dir;
  WriteTestFile(dir.File(scan.id_scan + ".csv"), text);
  return EvaluateBenchmark({scan}, AppearancesFromAnnotations({scan}),
                           ReadPredictionFolder(dir.path()), options);
}

std::vector<bool> AlignedOutcomes(const BenchmarkResult& result) {
  std::vector<bool> aligned;
  for (const GroundTruthOutcome& outcome : result.outcomes) aligned.push_back(outcome.aligned);
  return aligned;
}

std::string AllWarnings(const BenchmarkResult& result) {
  std::string text;
  for (const std::string& warning : result.warnings) text += warning + "\n";
  return text;
}

TEST(Benchmark, FirstRowOfAFileWithoutHeaderCounts) {
  const ScanAnnotation scan = MakeScan("scene0001_00", 7);
  const auto rows = GtFields(scan);
  const BenchmarkResult without = ScoreCsv(scan, Csv(rows, false));
  EXPECT_EQ(without.Aligned(), 6);  // Before: 5, the first row was dropped as a "header".
  EXPECT_EQ(without.num_predictions, 6);
  EXPECT_TRUE(without.warnings.empty()) << AllWarnings(without);
  const BenchmarkResult with = ScoreCsv(scan, Csv(rows, true));
  EXPECT_EQ(with.Aligned(), 6);
  EXPECT_EQ(with.num_predictions, 6);  // The header is not a prediction ...
  EXPECT_EQ(with.num_predictions_skipped, 0);  // ... and skipped as an unknown key.
  EXPECT_EQ(with.outcomes[0].prediction_index, 0);
  EXPECT_DOUBLE_EQ(with.ClassAverage(), without.ClassAverage());
}

TEST(Benchmark, QuotedFieldsAreRead) {
  const ScanAnnotation scan = MakeScan("scene0001_00", 7);
  EXPECT_EQ(ScoreCsv(scan, Csv(GtFields(scan), true, /*quoted=*/true)).Aligned(), 6);
  EXPECT_EQ(ScoreCsv(scan, Csv(GtFields(scan), false, /*quoted=*/true)).Aligned(), 6);
}

TEST(Benchmark, RowsThePublicScriptToleratesAreScoredAsThere) {
  const ScanAnnotation scan = MakeScan("scene0001_00", 7);
  auto rows = GtFields(scan);
  rows[0][3] = "nan";                     // Chair: a miss.
  rows[2][9] = "0";                       // Table, scale (0, s, s): mean ratio 2/3, a miss.
  rows[3][10] = "-" + rows[3][10];        // Bin, negative scale: a miss.
  rows[4][5] = rows[4][6] = rows[4][7] = rows[4][8] = "0";  // Bed, zero quaternion: 180 deg.
  rows[5].push_back("0.9");               // Sofa, a 13th column: ignored.
  const std::string text = Csv(rows, true);
  const BenchmarkResult result = ScoreCsv(scan, text);
  EXPECT_EQ(AlignedOutcomes(result), std::vector<bool>({false, true, false, false, false, true}));
  EXPECT_EQ(result.num_predictions, 6);
  EXPECT_EQ(result.Total(), 6);
  // One warning per kind and file, naming the file and the first line.
  ASSERT_EQ(result.warnings.size(), 4u) << AllWarnings(result);
  const std::string warnings = AllWarnings(result);
  EXPECT_NE(warnings.find("scene0001_00.csv: line 2: a NaN or infinite number"), std::string::npos)
      << warnings;
  EXPECT_NE(warnings.find("line 4: scale (0, "), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("(and 1 more rows of this file)"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("line 6: zero quaternion"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("line 7: 13 columns"), std::string::npos) << warnings;
  // --strict: the first of them is an error naming file and line.
  BenchmarkOptions strict;
  strict.strict = true;
  try {
    ScoreCsv(scan, text, strict);
    ADD_FAILURE() << "--strict accepted a NaN";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("scene0001_00.csv: line 2:"), std::string::npos)
        << error.what();
  }
}

TEST(Benchmark, ZeroQuaternionIs180DegreesAndZeroScaleFollowsTheFormula) {
  const ScanAnnotation scan = MakeScan("scene0001_00", 7);
  auto rows = GtFields(scan);
  rows[4][5] = rows[4][6] = rows[4][7] = rows[4][8] = "0";  // The bed (no symmetry).
  BenchmarkOptions loose;
  loose.max_rotation_deg = 180;
  EXPECT_TRUE(ScoreCsv(scan, Csv(rows, true), loose).outcomes[4].aligned);
  loose.max_rotation_deg = 179.9;
  EXPECT_FALSE(ScoreCsv(scan, Csv(rows, true), loose).outcomes[4].aligned);
  // Scale (0, 1.5 sy, 1.5 sz): the mean of the ratios is 1, so the public formula says 0 %.
  rows = GtFields(scan);
  const double sy = std::stod(rows[5][10]), sz = std::stod(rows[5][11]);
  rows[5][9] = "0";
  rows[5][10] = Num(1.5 * sy);
  rows[5][11] = Num(1.5 * sz);
  EXPECT_TRUE(ScoreCsv(scan, Csv(rows, true)).outcomes[5].aligned);
}

TEST(Benchmark, NonUnitQuaternionsAreNormalisedWithAWarning) {
  const ScanAnnotation scan = MakeScan("scene0001_00", 7);
  auto rows = GtFields(scan);
  for (int k = 5; k < 9; ++k) rows[2][k] = Num(0.5 * std::stod(rows[2][k]));
  for (int k = 5; k < 9; ++k) rows[3][k] = Num(3.0 * std::stod(rows[3][k]));
  const BenchmarkResult result = ScoreCsv(scan, Csv(rows, true));
  // The public script would give 2 acos(0.5) = 120 degrees for the first (a miss) and 0 degrees
  // for the second (|dot| > 1); caoa normalises both.
  EXPECT_EQ(result.Aligned(), 6);
  ASSERT_EQ(result.warnings.size(), 1u) << AllWarnings(result);
  EXPECT_NE(result.warnings[0].find("line 4: quaternion"), std::string::npos) << result.warnings[0];
  EXPECT_NE(result.warnings[0].find("normalised"), std::string::npos);
  EXPECT_NE(result.warnings[0].find("and 1 more rows"), std::string::npos);
}

TEST(Benchmark, NumbersAreReadOnlyForAllowedRows) {
  const ScanAnnotation scan = MakeScan("scene0001_00", 7);
  auto rows = GtFields(scan);
  // An unknown CAD with words for numbers, and one with too few fields: skipped unread.
  rows.insert(rows.begin() + 1, {"03001627", "not_here", "a", "b"});
  rows.push_back({"04379243", "unknown", "1", "2", "3", "x", "0", "0", "0", "1", "1", "1"});
  const BenchmarkResult result = ScoreCsv(scan, Csv(rows, false));
  EXPECT_EQ(result.Aligned(), 6);
  EXPECT_EQ(result.num_predictions, 8);
  EXPECT_EQ(result.num_predictions_skipped, 2);
  // An allowed row whose number is not one stops the public script: an InputError here.
  rows = GtFields(scan);
  rows[1][4] = "two";
  try {
    ScoreCsv(scan, Csv(rows, true));
    ADD_FAILURE() << "accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("scene0001_00.csv: line 3: column 5 (tz)"),
              std::string::npos)
        << error.what();
  }
  rows = GtFields(scan);
  rows[1].resize(11);
  EXPECT_THROW(ScoreCsv(scan, Csv(rows, true)), InputError);
  // ... but not once the appearances are used up: then it is skipped before being read.
  rows = GtFields(scan);
  rows.push_back(rows[0]);
  rows.back()[2] = "garbage";
  EXPECT_EQ(ScoreCsv(scan, Csv(rows, true)).Aligned(), 6);
}

TEST(Benchmark, IdsWithSpacesMatchNothing) {
  const ScanAnnotation scan = MakeScan("scene0001_00", 7);
  auto rows = GtFields(scan);
  rows[2][1] += " ";
  rows[3][0] = " " + rows[3][0];
  const std::string text = Csv(rows, false);
  const BenchmarkResult result = ScoreCsv(scan, text);
  EXPECT_EQ(AlignedOutcomes(result), std::vector<bool>({true, true, false, false, true, true}));
  EXPECT_EQ(result.num_predictions_skipped, 2);
  ASSERT_EQ(result.warnings.size(), 1u) << AllWarnings(result);
  EXPECT_NE(result.warnings[0].find("line 3: CAD '04379243','table_square '"), std::string::npos)
      << result.warnings[0];
  BenchmarkOptions strict;
  strict.strict = true;
  EXPECT_THROW(ScoreCsv(scan, text, strict), InputError);
}

TEST(Benchmark, EmptyFileCountsItsScanWithNothingAligned) {
  const std::vector<ScanAnnotation> scans = {MakeScan("scene0001_00", 1),
                                             MakeScan("scene0002_00", 2)};
  ScopedTempDir dir;
  WriteTestFile(dir.File("scene0001_00.csv"), "");
  WriteTestFile(dir.File("scene0002_00.csv"), Csv(GtFields(scans[1]), true));
  const auto predictions = ReadPredictionFolder(dir.path());
  const BenchmarkResult result =
      EvaluateBenchmark(scans, AppearancesFromAnnotations(scans), predictions);
  EXPECT_EQ(result.NumScans(), 2);
  EXPECT_EQ(result.Aligned(), 6);
  EXPECT_EQ(result.Total(), 12);
  ASSERT_EQ(result.warnings.size(), 1u) << AllWarnings(result);
  EXPECT_NE(result.warnings[0].find("scene0001_00.csv: no rows"), std::string::npos);
  BenchmarkOptions strict;
  strict.strict = true;
  EXPECT_THROW(EvaluateBenchmark(scans, AppearancesFromAnnotations(scans), predictions, strict),
               InputError);
  // A header alone is a scan without predictions, without a warning.
  WriteTestFile(dir.File("scene0001_00.csv"), Csv({}, true));
  const BenchmarkResult header_only = EvaluateBenchmark(
      scans, AppearancesFromAnnotations(scans), ReadPredictionFolder(dir.path()), strict);
  EXPECT_EQ(header_only.Total(), 12);
  EXPECT_TRUE(header_only.warnings.empty());
}

TEST(Benchmark, ThresholdOptionsAreInputErrorsNamingTheOption) {
  const std::vector<ScanAnnotation> scans = {MakeScan("scene0001_00", 1)};
  for (double bad : {-5.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    BenchmarkOptions options;
    options.max_rotation_deg = bad;
    try {
      EvaluateBenchmark(scans, AppearancesFromAnnotations(scans), GtPredictions(scans), options);
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& error) {
      EXPECT_EQ(error.path(), "--max-rotation") << error.what();
    }
  }
  BenchmarkOptions options;
  options.max_translation_m = -0.1;
  EXPECT_THROW(options.Check(), InputError);
  options = BenchmarkOptions();
  options.max_scale_percent = std::nan("");
  EXPECT_THROW(options.Check(), InputError);
  options = BenchmarkOptions();
  options.max_scale_percent = 0;  // Zero is a (strict) threshold, not an error.
  EXPECT_NO_THROW(options.Check());
}

TEST(Benchmark, DegenerateScaleGroundTruthIsScoredNotRefused) {
  ScanAnnotation scan = MakeScan("scene0001_00", 7);
  Rng rng(5);
  AlignedModel display = MakeModel("03211117", "flat_tv", Symmetry::kNone, &rng);
  display.world_from_cad.scale = Eigen::Vector3d(0.65, 0.62, 8.9e-12);  // As in real data.
  scan.aligned_models.insert(scan.aligned_models.begin() + 1, display);
  // Its GT row is written as it is (the scale near 1e-12 kept) and matches itself exactly.
  const auto rows = GtFields(scan);
  EXPECT_LT(std::stod(rows[1][11]), 1e-11);
  const BenchmarkResult result = ScoreCsv(scan, Csv(rows, true));
  EXPECT_EQ(result.Total(), 7);
  EXPECT_EQ(result.Aligned(), 7);
  EXPECT_EQ(result.per_class.at(BenchmarkClass::kDisplay).total, 1);
  // Any real thickness is off by a factor of about 1e9 on that axis: never aligned; the other
  // models still are.
  auto thick = rows;
  thick[1][11] = "0.02";
  const BenchmarkResult missed = ScoreCsv(scan, Csv(thick, true));
  EXPECT_EQ(AlignedOutcomes(missed),
            std::vector<bool>({true, false, true, true, true, true, true}));
  EXPECT_DOUBLE_EQ(missed.per_class.at(BenchmarkClass::kDisplay).Accuracy(), 0.0);
}

TEST(Benchmark, RealSceneWithADegenerateDisplay) {
  CAOA_REQUIRE_REAL_DATA();
  const ScanAnnotation scan = ReadS2cScene(RealDataDir() +
                                           "/s2c_completion/per_scene/s2c_v2_completion_"
                                           "scene0056_00.json");
  ASSERT_EQ(scan.aligned_models.size(), 19u);
  const AlignedModel& display = scan.aligned_models[8];
  ASSERT_EQ(display.catid_cad, "03211117");
  ASSERT_LT(display.world_from_cad.scale.minCoeff(), 1e-11);
  // The GT as predictions, through the CSV writer and reader: every model aligned, the display too.
  ScopedTempDir dir;
  std::vector<PredictionRow> gt = GroundTruthAsPredictions(scan);
  EXPECT_LT(gt[8].pose.scale.minCoeff(), 1e-11);  // Written as it is.
  WritePredictionCsv(dir.File("scene0056_00.csv"), gt);
  const CadAppearances appearances = AppearancesFromAnnotations({scan});
  const BenchmarkResult result =
      EvaluateBenchmark({scan}, appearances, ReadPredictionFolder(dir.path()));
  EXPECT_EQ(result.Total(), 19);
  EXPECT_EQ(result.Aligned(), 19);
  EXPECT_TRUE(result.warnings.empty()) << AllWarnings(result);
  // A display 2 cm thick instead: missed; the 18 others still align.
  gt[8].pose.scale.z() = 0.02;
  WritePredictionCsv(dir.File("scene0056_00.csv"), gt);
  const BenchmarkResult thick =
      EvaluateBenchmark({scan}, appearances, ReadPredictionFolder(dir.path()));
  EXPECT_EQ(thick.Aligned(), 18);
  EXPECT_FALSE(thick.outcomes[8].aligned);
}

}  // namespace
}  // namespace caoa
