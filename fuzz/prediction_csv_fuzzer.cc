// libFuzzer target: the Scan2CAD benchmark prediction CSV readers (io/prediction_csv.h): the
// Python-csv-like row reader the evaluator uses, the per-row scorability check, and the strict
// reader.
#include "caoa/io/prediction_csv.h"

#include <cmath>

#include "caoa/util/logging.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  FLAGS_minloglevel = 2;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = caoa_fuzz::WriteInput("input.csv", data, size);
  try {
    int last_line = 0;
    for (const caoa::PredictionRow& row : caoa::ReadPredictionRows(path)) {
      CAOA_FUZZ_ASSERT(row.line > last_line);
      last_line = row.line;
      CAOA_FUZZ_ASSERT(row.num_fields >= 1);
      try {
        caoa::CheckPredictionRowScorable(row, /*strict=*/false);
        CAOA_FUZZ_ASSERT(row.error.empty());
        // A scorable row's rotation is unit, all zero or NaN (never an overflow).
        const double norm = row.pose.rotation.norm();
        CAOA_FUZZ_ASSERT(std::isnan(norm) || norm == 0.0 || std::abs(norm - 1.0) < 1e-9);
        for (caoa::PredictionRowIssue issue : caoa::FindPredictionRowIssues(row)) {
          CAOA_FUZZ_ASSERT(!caoa::DescribePredictionRowIssue(row, issue).empty());
        }
      } catch (const caoa::InputError& error) {
        CAOA_FUZZ_ASSERT(!row.error.empty());
        caoa_fuzz::CheckNamesFile(error, path);
      }
    }
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  try {
    for (const caoa::PredictionRow& row : caoa::ReadPredictionCsv(path)) {
      CAOA_FUZZ_ASSERT(row.raw_wxyz.allFinite());
      CAOA_FUZZ_ASSERT(row.pose.Matrix().allFinite());
      CAOA_FUZZ_ASSERT((row.pose.scale.array() > 0).all());
    }
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  return 0;
}
