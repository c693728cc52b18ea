#include "caoa/eval/eval_job.h"

#include <cstdio>
#include <map>
#include <set>

#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"

namespace caoa {

namespace {
std::vector<ScanAnnotation> ReadAnnotations(const std::string& path) {
  return DirectoryExists(path) ? ReadS2cFolder(path) : ReadFullAnnotations(path);
}
}  // namespace

void EvalJobOptions::Check() const {
  benchmark.Check();  // Usage errors first: a bad threshold names its option.
  CAOA_CHECK_INPUT(!annotations.empty(), "--annotations", "required");
  CAOA_CHECK_INPUT(FileExists(annotations) || DirectoryExists(annotations), annotations,
                   "annotations not found");
  CAOA_CHECK_INPUT(appearances.empty() || FileExists(appearances), appearances,
                   "cad_appearances file not found");
  CAOA_CHECK_INPUT(DirectoryExists(predictions), predictions, "prediction folder not found");
  benchmark.Check();
}

BenchmarkResult EvaluatePredictions(const EvalJobOptions& options) {
  options.Check();
  const std::vector<ScanAnnotation> annotations = ReadAnnotations(options.annotations);
  CadAppearances appearances;
  if (options.appearances.empty()) {
    LOG(INFO) << "no --appearances given: using the models annotated in each scan";
    appearances = AppearancesFromAnnotations(annotations);
  } else {
    appearances = ReadCadAppearances(options.appearances);
  }
  const auto predictions = ReadPredictionFolder(options.predictions);
  CAOA_CHECK_INPUT(!predictions.empty(), options.predictions, "no .csv prediction files");
  const BenchmarkResult result =
      EvaluateBenchmark(annotations, appearances, predictions, options.benchmark);
  for (const std::string& warning : result.warnings) LOG(WARNING) << warning;
  if (!options.output_json.empty()) {
    WriteFileAtomic(options.output_json, BenchmarkResultToJson(result, options.benchmark));
  }
  return result;
}

BenchmarkResult RunEvalJob(const EvalJobOptions& options) {
  const BenchmarkResult result = EvaluatePredictions(options);
  const std::vector<std::pair<std::string, BenchmarkResult>> rows = {{options.label, result}};
  std::printf("Scan2CAD benchmark: %d scans, %d/%d aligned (%d predictions, %d skipped)\n\n",
              result.NumScans(), result.Aligned(), result.Total(), result.num_predictions,
              result.num_predictions_skipped);
  std::printf("All nine classes:\n\n%s\n",
              FormatBenchmarkTable(rows, TableLayout::kNineClasses).c_str());
  std::printf("CAOA paper, Table 1 columns:\n\n%s",
              FormatBenchmarkTable(rows, TableLayout::kPaper).c_str());
  if (!options.output_json.empty()) std::printf("\nwrote %s\n", options.output_json.c_str());
  return result;
}

int WriteGroundTruthCsvs(const std::string& annotations, const std::string& out_dir,
                         const std::vector<std::string>& only_scans) {
  CAOA_CHECK_INPUT(FileExists(annotations) || DirectoryExists(annotations), annotations,
                   "annotations not found");
  // Everything is read and converted before the first file is written: a failure leaves the
  // output folder as it was.
  const std::set<std::string> wanted(only_scans.begin(), only_scans.end());
  std::map<std::string, std::vector<PredictionRow>> files;
  for (const ScanAnnotation& scan : ReadAnnotations(annotations)) {
    if (!wanted.empty() && !wanted.count(scan.id_scan)) continue;
    CAOA_CHECK_INPUT(!files.count(scan.id_scan), annotations,
                     "scan " << scan.id_scan << " is annotated twice");
    files[scan.id_scan] = GroundTruthAsPredictions(scan);
  }
  std::string missing;
  for (const std::string& id : wanted) {
    if (!files.count(id)) missing += (missing.empty() ? "" : ", ") + id;
  }
  CAOA_CHECK_INPUT(missing.empty(), annotations, "no annotation for --scans " << missing);
  CAOA_CHECK_INPUT(!files.empty(), annotations, "no annotated scans");
  CreateDirectories(out_dir);
  for (const auto& [id_scan, rows] : files) {
    WritePredictionCsv(JoinPaths(out_dir, id_scan + ".csv"), rows);
  }
  return static_cast<int>(files.size());
}

}  // namespace caoa
