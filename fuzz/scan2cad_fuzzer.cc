// libFuzzer target: the Scan2CAD readers, each on the same bytes: full_annotations.json (array of
// scan records), an S2C-Completion per-scene file (one record) and cad_appearances.json.
#include "caoa/io/scan2cad.h"

#include "fuzz/fuzz_common.h"

namespace {

void CheckScan(const caoa::ScanAnnotation& scan) {
  CAOA_FUZZ_ASSERT(scan.world_from_scan.Matrix().allFinite());
  for (const caoa::AlignedModel& model : scan.aligned_models) {
    CAOA_FUZZ_ASSERT(model.world_from_cad.Matrix().allFinite());
    CAOA_FUZZ_ASSERT(model.bbox.allFinite() && model.center.allFinite());
    CAOA_FUZZ_ASSERT(model.keypoints_cad.size() % 3 == 0);
    CAOA_FUZZ_ASSERT(model.keypoints_scan.size() % 3 == 0);
    CAOA_FUZZ_ASSERT(model.scannet_instance_id >= -1);
    CAOA_FUZZ_ASSERT(caoa::SymmetryOrder(model.sym) >= 1);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = caoa_fuzz::WriteInput("input.json", data, size);
  try {
    for (const caoa::ScanAnnotation& scan : caoa::ReadFullAnnotations(path)) CheckScan(scan);
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  try {
    CheckScan(caoa::ReadS2cScene(path));
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  try {
    for (const auto& [scan, counts] : caoa::ReadCadAppearances(path)) {
      for (const auto& [key, count] : counts) CAOA_FUZZ_ASSERT(count >= 0);
    }
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  return 0;
}
