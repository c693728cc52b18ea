// `caoa eval` and `caoa gt-to-csv` as a user runs them: exit codes, warnings, --strict, and the
// whole real S2C-Completion annotation (1,505 scans, 74 models with a degenerate scale).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>

#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/io/scan2cad.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

using CommandRun = CommandResult;

CommandRun RunCaoa(const std::string& arguments) {
  return RunShellCommand(std::string(CAOA_BINARY) + " " + arguments);
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// `row` (one CSV line) with field `index` replaced by `value`.
std::string WithField(const std::string& row, int index, const std::string& value) {
  size_t begin = 0;
  for (int i = 0; i < index; ++i) begin = row.find(',', begin) + 1;
  size_t end = row.find_first_of(",\n", begin);
  return row.substr(0, begin) + value + row.substr(end);
}

// One scan of three models, its annotation and appearances, and its GT as CSV rows.
class EvalTolerance : public ::testing::Test {
 protected:
  void SetUp() override {
    scan_.id_scan = "scene0007_00";
    scan_.world_from_scan = Pose9::FromWxyz(Eigen::Vector3d(1, 0, 0), {M_SQRT1_2, -M_SQRT1_2, 0, 0},
                                            Eigen::Vector3d::Ones());
    for (int i = 0; i < 3; ++i) {
      AlignedModel model;
      model.catid_cad = i == 2 ? "04379243" : "03001627";
      model.id_cad = "model" + std::to_string(i);
      model.world_from_cad = Pose9::FromWxyz(Eigen::Vector3d(2 * i, 0, -i), {1, 0, 0, 0},
                                             Eigen::Vector3d(0.5, 0.8, 0.5));
      model.center = Eigen::Vector3d(0, 0.1, 0);
      scan_.aligned_models.push_back(model);
    }
    annotations_ = dir_.File("full_annotations.json");
    WriteFullAnnotations(annotations_, {scan_});
    WriteCadAppearances(dir_.File("cad_appearances.json"), AppearancesFromAnnotations({scan_}));
    CreateDirectories(dir_.File("pred"));
    for (const PredictionRow& row : GroundTruthAsPredictions(scan_)) {
      const Pose9& p = row.pose;
      const auto q = p.RotationWxyz();
      char line[512];
      std::snprintf(line, sizeof(line),
                    "%s,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                    "%.17g,%.17g\n",
                    row.catid_cad.c_str(), row.id_cad.c_str(), p.translation.x(), p.translation.y(),
                    p.translation.z(), q[0], q[1], q[2], q[3], p.scale.x(), p.scale.y(),
                    p.scale.z());
      rows_.push_back(line);
    }
  }
  void WritePredictions(const std::string& text) {
    WriteTestFile(dir_.File("pred/scene0007_00.csv"), text);
  }
  std::string Args() const {
    return "eval --annotations " + annotations_ + " --appearances " +
           dir_.File("cad_appearances.json") + " --predictions " + dir_.File("pred");
  }
  ScopedTempDir dir_;
  ScanAnnotation scan_;
  std::string annotations_;
  std::vector<std::string> rows_;  // GT rows, one CSV line each.
};

TEST_F(EvalTolerance, BadThresholdsAreUsageErrorsNamingTheOption) {
  WritePredictions(rows_[0] + rows_[1] + rows_[2]);
  for (const std::string bad : {"--max-rotation -5", "--max-rotation nan", "--max-scale -1",
                                "--max-translation inf", "--max-translation -0.2"}) {
    const CommandRun run = RunCaoa(Args() + " " + bad);
    EXPECT_EQ(run.exit_code, 2) << bad << "\n" << run.output;
    EXPECT_TRUE(Contains(run.output, bad.substr(0, bad.find(' ')))) << run.output;
    EXPECT_FALSE(Contains(run.output, "internal error")) << run.output;
  }
  EXPECT_EQ(RunCaoa(Args() + " --max-rotation abc").exit_code, 2);  // CLI11's own check.
  const CommandRun zero = RunCaoa(Args() + " --max-rotation 0 --max-translation 0 --max-scale 0");
  EXPECT_EQ(zero.exit_code, 0) << zero.output;
}

TEST_F(EvalTolerance, FilesWithoutHeaderScoreEveryRow) {
  WritePredictions(rows_[0] + rows_[1] + rows_[2]);
  const CommandRun run = RunCaoa(Args());
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "1 scans, 3/3 aligned (3 predictions, 0 skipped)"))
      << run.output;
  EXPECT_FALSE(Contains(run.output, "header")) << run.output;
}

TEST_F(EvalTolerance, ToleratedRowsWarnAndStrictRefuses) {
  WritePredictions(rows_[0] + WithField(rows_[1], 2, "nan") + rows_[2]);
  const CommandRun run = RunCaoa(Args());
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "2/3 aligned")) << run.output;
  EXPECT_TRUE(Contains(run.output, "scene0007_00.csv: line 2: a NaN or infinite number"))
      << run.output;
  const CommandRun strict = RunCaoa(Args() + " --strict");
  EXPECT_EQ(strict.exit_code, 2) << strict.output;
  EXPECT_TRUE(Contains(strict.output, "scene0007_00.csv: line 2:")) << strict.output;
  EXPECT_TRUE(Contains(strict.output, "--strict")) << strict.output;
}

TEST_F(EvalTolerance, EmptyFileCountsItsScan) {
  WritePredictions("");
  const CommandRun run = RunCaoa(Args());
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "1 scans, 0/3 aligned")) << run.output;
  EXPECT_TRUE(Contains(run.output, "no rows")) << run.output;
  EXPECT_EQ(RunCaoa(Args() + " --strict").exit_code, 2);
}

TEST_F(EvalTolerance, QuotedFieldsAndSpacesAroundIds) {
  std::string quoted;
  for (const std::string& row : rows_) {
    std::string line = "\"";
    for (char c : row.substr(0, row.size() - 1))
      line += c == ',' ? std::string("\",\"") : std::string(1, c);
    quoted += line + "\"\r\n";
  }
  WritePredictions(quoted);
  EXPECT_TRUE(Contains(RunCaoa(Args()).output, "3/3 aligned"));
  // "model1 " is not "model1" for the public script: no match.
  WritePredictions(rows_[0] + WithField(rows_[1], 1, "model1 ") + rows_[2]);
  const CommandRun run = RunCaoa(Args());
  EXPECT_TRUE(Contains(run.output, "2/3 aligned")) << run.output;
  EXPECT_TRUE(Contains(run.output, "spaces")) << run.output;
}

TEST_F(EvalTolerance, GtToCsvWritesNothingWhenItFails) {
  // A --scans id without annotation: refused before anything is written.
  const CommandRun missing = RunCaoa("gt-to-csv --annotations " + annotations_ + " --out " +
                                     dir_.File("out") + " --scans scene0007_00,scene9999_00");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_TRUE(Contains(missing.output, "scene9999_00")) << missing.output;
  EXPECT_FALSE(DirectoryExists(dir_.File("out")));
  // A model with two flat axes cannot be decomposed: named, and still nothing written (the good
  // scan comes first).
  ScanAnnotation bad = scan_;
  bad.id_scan = "scene0008_00";
  bad.aligned_models[1].world_from_cad.scale = Eigen::Vector3d(0.5, 1e-13, 1e-13);
  WriteFullAnnotations(dir_.File("bad.json"), {scan_, bad});
  const CommandRun flat =
      RunCaoa("gt-to-csv --annotations " + dir_.File("bad.json") + " --out " + dir_.File("out"));
  EXPECT_EQ(flat.exit_code, 2) << flat.output;
  EXPECT_TRUE(Contains(flat.output, "scene0008_00")) << flat.output;
  EXPECT_TRUE(Contains(flat.output, "aligned_models[1]")) << flat.output;
  EXPECT_FALSE(Contains(flat.output, "internal error")) << flat.output;
  EXPECT_FALSE(DirectoryExists(dir_.File("out")));
  // `caoa eval` names it the same way.
  WriteTestFile(dir_.File("pred/scene0008_00.csv"), "");
  const CommandRun eval = RunCaoa("eval --annotations " + dir_.File("bad.json") +
                                  " --predictions " + dir_.File("pred"));
  EXPECT_EQ(eval.exit_code, 2) << eval.output;
  EXPECT_TRUE(Contains(eval.output, "scene0008_00, aligned_models[1]")) << eval.output;
}

// Every real annotation, degenerate scales included (74 models in 58 scans, one scale component
// near 1e-12): `caoa gt-to-csv` writes all 1,505 files, `caoa eval` scores them, every model
// counted and aligned. scene0056_00's display is one of them.
TEST(EvalRealData, AllRealScansThroughGtToCsvAndEval) {
  CAOA_REQUIRE_REAL_DATA();
  ScopedTempDir dir;
  const std::string annotations = RealDataDir() + "/s2c_completion/per_scene";
  const std::string appearances = RealDataDir() + "/scan2cad/cad_appearances.json";
  const CommandRun exported =
      RunCaoa("gt-to-csv --annotations " + annotations + " --out " + dir.File("gt"));
  ASSERT_EQ(exported.exit_code, 0) << exported.output;
  EXPECT_TRUE(Contains(exported.output, "wrote 1505 prediction files")) << exported.output;
  const std::vector<PredictionRow> display_scan =
      ReadPredictionCsv(dir.File("gt/scene0056_00.csv"));
  ASSERT_EQ(display_scan.size(), 19u);
  EXPECT_LT(display_scan[8].pose.scale.minCoeff(), 1e-11);  // Written as it is.
  const CommandRun eval = RunCaoa("eval --annotations " + annotations + " --appearances " +
                                  appearances + " --predictions " + dir.File("gt") +
                                  " --strict --output-json " + dir.File("result.json"));
  ASSERT_EQ(eval.exit_code, 0) << eval.output.substr(0, 4000);
  EXPECT_TRUE(Contains(eval.output, "1505 scans, 14218/14218 aligned"))
      << eval.output.substr(0, 2000);
}

}  // namespace
}  // namespace caoa
