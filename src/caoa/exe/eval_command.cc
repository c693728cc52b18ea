#include "caoa/exe/eval_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <set>

#include "caoa/exe/commands.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"

namespace caoa {

namespace {
std::vector<ScanAnnotation> ReadAnnotations(const std::string& path) {
  return DirectoryExists(path) ? ReadS2cFolder(path) : ReadFullAnnotations(path);
}
}  // namespace

void EvalCommandOptions::Check() const {
  benchmark.Check();  // Usage errors first: a bad threshold names its option.
  CAOA_CHECK_INPUT(!annotations.empty(), "--annotations", "required");
  CAOA_CHECK_INPUT(FileExists(annotations) || DirectoryExists(annotations), annotations,
                   "annotations not found");
  CAOA_CHECK_INPUT(appearances.empty() || FileExists(appearances), appearances,
                   "cad_appearances file not found");
  CAOA_CHECK_INPUT(DirectoryExists(predictions), predictions, "prediction folder not found");
  benchmark.Check();
}

BenchmarkResult RunEvalJob(const EvalCommandOptions& options) {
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

  const std::vector<std::pair<std::string, BenchmarkResult>> rows = {{options.label, result}};
  std::printf("Scan2CAD benchmark: %d scans, %d/%d aligned (%d predictions, %d skipped)\n\n",
              result.NumScans(), result.Aligned(), result.Total(), result.num_predictions,
              result.num_predictions_skipped);
  std::printf("All nine classes:\n\n%s\n", FormatBenchmarkTable(rows, TableLayout::kNineClasses).c_str());
  std::printf("CAOA paper, Table 1 columns:\n\n%s", FormatBenchmarkTable(rows, TableLayout::kPaper).c_str());
  if (!options.output_json.empty()) {
    WriteFileAtomic(options.output_json, BenchmarkResultToJson(result, options.benchmark));
    std::printf("\nwrote %s\n", options.output_json.c_str());
  }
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

int RunGtToCsv(int argc, char** argv) {
  std::string annotations, out;
  std::vector<std::string> scans;
  CLI::App app("Write annotated ground truth as Scan2CAD benchmark prediction CSVs",
               "caoa gt-to-csv");
  app.add_option("--annotations", annotations,
                 "full_annotations.json, or a folder of S2C-Completion per-scene JSON files")
      ->required();
  app.add_option("--out", out, "output folder for <scan>.csv")->required();
  app.add_option("--scans", scans, "only these scan ids")->delimiter(',');
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  std::printf("wrote %d prediction files to %s\n", WriteGroundTruthCsvs(annotations, out, scans),
              out.c_str());
  return 0;
}

int RunEval(int argc, char** argv) {
  EvalCommandOptions options;
  CLI::App app("Score Scan2CAD prediction CSVs exactly like the public benchmark", "caoa eval");
  app.add_option("--annotations", options.annotations,
                 "full_annotations.json, or a folder of S2C-Completion per-scene JSON files")
      ->required();
  app.add_option("--appearances", options.appearances,
                 "cad_appearances.json (default: derived from the annotations)");
  app.add_option("--predictions", options.predictions, "folder of <scan>.csv")->required();
  app.add_option("--output-json", options.output_json, "write the result as JSON here");
  app.add_option("--label", options.label, "row label in the tables");
  app.add_option("--max-translation", options.benchmark.max_translation_m, "metres (0.2)");
  app.add_option("--max-rotation", options.benchmark.max_rotation_deg, "degrees (20)");
  app.add_option("--max-scale", options.benchmark.max_scale_percent, "percent (20)");
  app.add_flag("--strict", options.benchmark.strict,
               "stop (exit 2) at the first warning: rows the public script tolerates (NaN, zero or "
               "negative scale, zero or non-unit quaternion, extra columns), an empty file, ids "
               "with surrounding spaces, scans without annotations or appearances");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  RunEvalJob(options);
  return 0;
}

}  // namespace caoa
