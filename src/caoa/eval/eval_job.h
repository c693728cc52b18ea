// The jobs behind `caoa eval` (the Scan2CAD benchmark on a folder of prediction CSVs) and
// `caoa gt-to-csv` (annotated ground truth as prediction CSVs).
#pragma once

#include <string>
#include <vector>

#include "caoa/eval/scan2cad_benchmark.h"

namespace caoa {

struct EvalJobOptions {
  // Scan2CAD full_annotations.json, or a folder of S2C-Completion per-scene JSON files.
  std::string annotations;
  // cad_appearances.json; empty = derived from the annotations (each annotated model once).
  std::string appearances;
  std::string predictions;            // Folder of <scan>.csv.
  std::string output_json;            // Optional: write the machine-readable result here.
  std::string label = "predictions";  // Row label in the printed tables.
  BenchmarkOptions benchmark;         // Thresholds and --strict.
  void Check() const;  // Throws InputError on bad thresholds (naming the option), missing inputs.
};

// Loads everything, scores, logs the warnings, writes the JSON (atomically) when asked; prints
// nothing (what the Python bindings call).
BenchmarkResult EvaluatePredictions(const EvalJobOptions& options);

// EvaluatePredictions, then both table layouts printed to stdout.
BenchmarkResult RunEvalJob(const EvalJobOptions& options);

// Reads Scan2CAD annotations (full_annotations.json or a folder of S2C-Completion files) and
// writes their ground truth as benchmark prediction CSVs (<out>/<scan>.csv, with a header row),
// optionally only for the scans listed. Models with a degenerate scale (one component near 1e-12,
// as in 74 real models) are written as they are. Everything is read and converted first: on an
// InputError (unreadable annotations, a listed scan without annotation, a pose that cannot be
// decomposed) nothing is written. Returns the number of files written.
int WriteGroundTruthCsvs(const std::string& annotations, const std::string& out_dir,
                         const std::vector<std::string>& only_scans = {});

}  // namespace caoa
