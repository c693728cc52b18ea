// The Scan2CAD alignment benchmark, computed exactly as its public evaluation script
// (Routines/Script/EvaluateBenchmark.py): see docs/scan2cad-benchmark.md in the project's shared
// folder and EvaluateBenchmark() below for every rule.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "caoa/io/categories.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/io/scan2cad.h"

namespace caoa {

struct BenchmarkOptions {
  double max_translation_m = 0.20;    // |t - t_gt| <= 20 cm.
  double max_rotation_deg = 20.0;     // Symmetry-aware quaternion angle <= 20 degrees.
  double max_scale_percent = 20.0;    // 100 |mean(s / s_gt) - 1| <= 20.
  // Every warning (rows the public script tolerates, an empty file, ids with spaces, scans
  // without annotations or appearances) becomes an InputError.
  bool strict = false;
  // Throws InputError naming the option (--max-translation, ...) unless each threshold is a
  // finite number >= 0.
  void Check() const;
};

// Errors of one prediction against one GT model, as the benchmark computes them.
struct AlignmentErrors {
  double translation_m = 0.0;
  double rotation_deg = 0.0;
  double scale_percent = 0.0;
  bool Passes(const BenchmarkOptions& options) const {
    return translation_m <= options.max_translation_m &&
           rotation_deg <= options.max_rotation_deg && scale_percent <= options.max_scale_percent;
  }
};

// `symmetry` is the label of the predicted CAD model (as in the public script). The errors follow
// the public formulas on the values as they are: a NaN gives a NaN error (a miss), the scale is
// signed, a zero predicted rotation (all four coefficients 0, as ReadPredictionRows stores a zero
// quaternion) gives 180 degrees. The predicted rotation is normalised and |dot| clamped to 1 (the
// public script does neither and returns 0 degrees when |dot| > 1).
AlignmentErrors ComputeAlignmentErrors(const Pose9& predicted, const Pose9& ground_truth,
                                       Symmetry symmetry);

struct ClassCounts {
  int aligned = 0;
  int total = 0;
  double Accuracy() const { return total > 0 ? static_cast<double>(aligned) / total : 0.0; }
};

// What happened to one GT model of an evaluated scan.
struct GroundTruthOutcome {
  std::string id_scan;
  int model_index = 0;  // Position in the scan's aligned_models.
  std::string catid_cad;
  std::string id_cad;
  bool aligned = false;
  int prediction_index = -1;  // Row (0-based, header excluded) of the CSV that matched it.
};

struct BenchmarkResult {
  std::map<BenchmarkClass, ClassCounts> per_class;  // Classes with at least one GT model.
  std::map<std::string, ClassCounts> per_scan;      // Evaluated scans only.
  std::vector<GroundTruthOutcome> outcomes;         // Every GT model of every evaluated scan.
  int num_predictions = 0;           // Rows of the evaluated scans, header rows excluded.
  int num_predictions_skipped = 0;   // Of those: not in cad_appearances or over the allowed count.
  // Scans without annotations or appearances, unknown CADs, and once per file each kind of row the
  // public script tolerates (naming the file, its first such line and how many there are).
  std::vector<std::string> warnings;

  int Aligned() const;
  int Total() const;
  int NumScans() const { return static_cast<int>(per_scan.size()); }
  double InstanceAverage() const;  // Total aligned / total GT ("Avg" in the CAOA paper).
  double ClassAverage() const;     // Mean of per-class accuracies over classes with GT.
};

// Scores `predictions` (scan id -> CSV rows, as ReadPredictionFolder returns them) row by row as
// the public script's loop does. Only scans that have predictions and annotations are evaluated
// (as in the public script, a scan without a CSV does not count; one with an empty CSV counts with
// nothing aligned). A row whose "catid_id" key (fields as read, not stripped) is not in the scan's
// appearances, or beyond its count, is skipped before its numbers are looked at: so a header row
// is skipped. Otherwise it uses up one appearance; a row that cannot be scored (PredictionRow::
// error: too few fields, a number that is not one) throws InputError naming file and line (the
// public script stops there too); the rest are compared in file order with the scan's remaining
// GT models of the same synset, in file order, and the first GT that passes all three thresholds
// is counted and removed. Tolerated oddities (FindPredictionRowIssues) are scored as the public
// script scores them and warned about once per file; with options.strict they throw.
BenchmarkResult EvaluateBenchmark(const std::vector<ScanAnnotation>& annotations,
                                  const CadAppearances& appearances,
                                  const std::map<std::string, std::vector<PredictionRow>>& predictions,
                                  const BenchmarkOptions& options = BenchmarkOptions());

// The ground truth of `scan`, written as benchmark predictions (pose in the scan frame, as the
// public script decomposes it; a model with one flat axis keeps its near-zero scale). Throws
// InputError naming the scan and model when a pose cannot be decomposed.
std::vector<PredictionRow> GroundTruthAsPredictions(const ScanAnnotation& scan);

enum class TableLayout {
  kNineClasses,  // All nine benchmark classes.
  kPaper,        // The CAOA paper's Table 1 columns: bath ... table, class avg, avg.
};
// A Markdown table with one row per labelled result, accuracies in percent (two decimals).
std::string FormatBenchmarkTable(const std::vector<std::pair<std::string, BenchmarkResult>>& rows,
                                 TableLayout layout);
// Machine-readable summary (per class, per scan, averages, counts, options).
std::string BenchmarkResultToJson(const BenchmarkResult& result, const BenchmarkOptions& options);

}  // namespace caoa
