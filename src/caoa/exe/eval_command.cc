// `caoa eval` and `caoa gt-to-csv`: option parsing only; the work is in caoa/eval/eval_job.h.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "caoa/eval/eval_job.h"
#include "caoa/exe/commands.h"

namespace caoa {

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
  EvalJobOptions options;
  CLI::App app("Score Scan2CAD prediction CSVs exactly like the public benchmark", "caoa eval");
  app.add_option("--annotations", options.annotations,
                 "full_annotations.json, or a folder of S2C-Completion per-scene JSON files")
      ->required();
  app.add_option("--appearances", options.appearances,
                 "cad_appearances.json (default: derived from the annotations)");
  app.add_option("--predictions", options.predictions, "folder of <scan>.csv")->required();
  app.add_option("--output-json", options.output_json, "write the result as JSON here");
  app.add_option("--label", options.label, "row label in the tables");
  app.add_option("--max-translation", options.benchmark.max_translation_m, "metres");
  app.add_option("--max-rotation", options.benchmark.max_rotation_deg, "degrees");
  app.add_option("--max-scale", options.benchmark.max_scale_percent, "percent");
  app.add_flag("--strict", options.benchmark.strict,
               "stop (exit 2) at the first warning: rows the public script tolerates (NaN, zero or "
               "negative scale, zero or non-unit quaternion, extra columns), an empty file, ids "
               "with surrounding spaces, scans without annotations or appearances");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  RunEvalJob(options);
  return 0;
}

}  // namespace caoa
