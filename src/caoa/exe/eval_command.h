// `caoa eval`: the Scan2CAD benchmark on a folder of prediction CSVs.
#pragma once

#include <string>

#include "caoa/eval/scan2cad_benchmark.h"

namespace caoa {

struct EvalCommandOptions {
  // Scan2CAD full_annotations.json, or a folder of S2C-Completion per-scene JSON files.
  std::string annotations;
  // cad_appearances.json; empty = derived from the annotations (each annotated model once).
  std::string appearances;
  std::string predictions;  // Folder of <scan>.csv.
  std::string output_json;  // Optional: write the machine-readable result here.
  std::string label = "predictions";  // Row label in the printed tables.
  BenchmarkOptions benchmark;
  void Check() const;  // Throws InputError on missing inputs.
};

// Loads everything, scores, prints both table layouts to stdout, writes the JSON (atomically).
BenchmarkResult RunEvalJob(const EvalCommandOptions& options);

// Reads Scan2CAD annotations (full_annotations.json or a folder of S2C-Completion files) and
// writes their ground truth as benchmark prediction CSVs (<out>/<scan>.csv), optionally only for
// the scans listed. Returns the number of files written.
int WriteGroundTruthCsvs(const std::string& annotations, const std::string& out_dir,
                         const std::vector<std::string>& only_scans = {});

}  // namespace caoa
