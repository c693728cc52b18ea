// libFuzzer target: the Scan2CAD benchmark prediction CSV reader (io/prediction_csv.h).
#include "caoa/io/prediction_csv.h"

#include "caoa/util/logging.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  FLAGS_minloglevel = 2;  // The reader warns about data-like header rows; keep the log quiet.
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = caoa_fuzz::WriteInput("input.csv", data, size);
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
