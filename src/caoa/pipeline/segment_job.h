// `caoa segment` over many scans: the built-in segmenter's instance masks of each scan in the
// ScanNet instance-prediction format (<out>/<scan>.txt + <out>/pred_mask/...), going on past a
// scan that fails and reporting every failure at the end, as `caoa align` does.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "caoa/pipeline/align_job.h"
#include "caoa/util/shard.h"

namespace caoa {

struct SegmentJobOptions {
  std::vector<std::string> scans;  // Scene folders or PLY files (ExpandScanPaths'ed).
  std::string segmenter;           // The model file (segmenter.json).
  std::string out_dir;
  Shard shard;
  // Keep the scans whose <scan>.txt exists and that the summary of an earlier run of this shard
  // records as written by the same model (its SHA-256); the others are segmented again.
  bool resume = false;
  uint64_t max_scan_vertices = kDefaultMaxScanVertices;  // As for `caoa align`.
  void Check() const;                                    // Throws InputError.
};

struct SegmentJobReport {
  int scans = 0;  // Of this shard.
  int written_scans = 0, resumed_scans = 0, instances = 0;
  std::vector<std::pair<std::string, std::string>> failures;  // Scan -> reason.
  std::string summary_path;
  std::string Summary() const;  // Human-readable lines.
};

// Segments every scan of the shard. The summary <out>/segment_summary[.<i>-of-<N>].json (the
// model's SHA-256, each scan's status and instance count or failure) is rewritten after every
// scan, so a killed run can be resumed. Throws InputError only for problems that concern all
// scans (options, the model, a summary that is not one); a scan's own problems are failures.
SegmentJobReport RunSegmentJob(const SegmentJobOptions& options);

}  // namespace caoa
