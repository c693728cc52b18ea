#include "caoa/eval/eval_job.h"

#include <gtest/gtest.h>

#include "caoa/io/prediction_csv.h"
#include "caoa/io/scan2cad.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

// Two annotated scans (three models each) and their ground truth as predictions.
class EvalJobTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* id : {"scene0005_00", "scene0006_00"}) {
      ScanAnnotation scan;
      scan.id_scan = id;
      scan.world_from_scan = Pose9::FromWxyz(
          Eigen::Vector3d(1, 0, 0), {M_SQRT1_2, -M_SQRT1_2, 0, 0}, Eigen::Vector3d::Ones());
      for (int i = 0; i < 3; ++i) {
        AlignedModel model;
        model.catid_cad = i == 2 ? "04379243" : "03001627";
        model.id_cad = "model" + std::to_string(i);
        model.world_from_cad = Pose9::FromWxyz(Eigen::Vector3d(i, 0, -i), {1, 0, 0, 0},
                                               Eigen::Vector3d(0.5, 0.8, 0.5));
        scan.aligned_models.push_back(model);
      }
      scans_.push_back(scan);
    }
    WriteFullAnnotations(dir_.File("full_annotations.json"), scans_);
    options_.annotations = dir_.File("full_annotations.json");
    options_.predictions = dir_.File("pred");
  }
  ScopedTempDir dir_;
  std::vector<ScanAnnotation> scans_;
  EvalJobOptions options_;
};

TEST_F(EvalJobTest, GroundTruthCsvsScoreFullMarksAndTheJsonIsWritten) {
  EXPECT_EQ(WriteGroundTruthCsvs(options_.annotations, options_.predictions), 2);
  EXPECT_EQ(ReadPredictionCsv(dir_.File("pred/scene0006_00.csv")).size(), 3u);
  options_.output_json = dir_.File("result.json");
  const BenchmarkResult result = RunEvalJob(options_);  // Appearances derived.
  EXPECT_EQ(result.Aligned(), 6);
  EXPECT_DOUBLE_EQ(result.InstanceAverage(), 1.0);
  EXPECT_EQ(ReadFileToString(options_.output_json),
            BenchmarkResultToJson(result, options_.benchmark));
}

TEST_F(EvalJobTest, RefusedInputsWriteNothing) {
  // A listed scan without annotation: nothing written.
  EXPECT_THROW(WriteGroundTruthCsvs(options_.annotations, options_.predictions,
                                    {"scene0005_00", "scene9999_00"}),
               InputError);
  EXPECT_FALSE(DirectoryExists(options_.predictions));
  EXPECT_EQ(WriteGroundTruthCsvs(options_.annotations, options_.predictions, {"scene0005_00"}), 1);
  EXPECT_FALSE(FileExists(dir_.File("pred/scene0006_00.csv")));
  // A bad threshold names its option; a missing prediction folder is named.
  options_.output_json = dir_.File("result.json");
  options_.benchmark.max_rotation_deg = -1;
  EXPECT_THROW(RunEvalJob(options_), InputError);
  options_.benchmark = BenchmarkOptions();
  options_.predictions = dir_.File("missing");
  EXPECT_THROW(RunEvalJob(options_), InputError);
  EXPECT_FALSE(FileExists(options_.output_json));
}

}  // namespace
}  // namespace caoa
