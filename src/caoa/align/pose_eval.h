// Distributions of 9-DoF pose errors with the Scan2CAD benchmark's symmetry-aware metric
// (ComputeAlignmentErrors) and the share of objects within its thresholds.
#pragma once

#include <string>
#include <vector>

#include "caoa/eval/scan2cad_benchmark.h"

namespace caoa {

// One object to score: poses in the raw CAD convention (scan_from_cad, as CompletionSample);
// `cad_center` is the CAD box centre, from which the benchmark convention (T(-center)) is formed.
struct PoseEvalItem {
  Pose9 predicted;
  Pose9 ground_truth;
  Symmetry symmetry = Symmetry::kNone;
  Eigen::Vector3d cad_center = Eigen::Vector3d::Zero();
};

struct ErrorDistribution {
  double mean = 0.0, median = 0.0, p90 = 0.0, max = 0.0;
};

struct PoseErrorSummary {
  int count = 0;
  std::vector<AlignmentErrors> errors;  // Per item, in input order.
  ErrorDistribution translation_m, rotation_deg, scale_percent;
  double share_translation = 0.0;  // Within max_translation_m (20 cm).
  double share_rotation = 0.0;     // Within max_rotation_deg (20 degrees).
  double share_scale = 0.0;        // Within max_scale_percent (20%).
  double share_all = 0.0;          // All three: the benchmark's "aligned".
  std::string ToString() const;    // One human-readable paragraph ("no test samples: not
                                   // evaluated" when count is 0).
};

PoseErrorSummary EvaluatePoses(const std::vector<PoseEvalItem>& items,
                               const BenchmarkOptions& options = BenchmarkOptions());

}  // namespace caoa
