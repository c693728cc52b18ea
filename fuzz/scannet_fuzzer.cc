// libFuzzer target: the ScanNet scene readers, each on the same bytes: <scene>.aggregation.json,
// <scene>_vh_clean_2.0.010000.segs.json and the <scene>.txt meta file; when the bytes are both a
// valid aggregation and a valid segmentation, the instances they define (BuildInstances).
#include "caoa/io/scannet.h"

#include <optional>

#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = caoa_fuzz::WriteInput("input.json", data, size);
  std::optional<caoa::Aggregation> aggregation;
  std::optional<caoa::Segmentation> segmentation;
  try {
    aggregation = caoa::ReadAggregation(path);
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  try {
    segmentation = caoa::ReadSegmentation(path);
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  if (aggregation && segmentation) {
    try {
      const caoa::ScanInstances instances = caoa::BuildInstances(*aggregation, *segmentation, path);
      CAOA_FUZZ_ASSERT(instances.vertex_instance.size() == segmentation->seg_indices.size());
      for (int g : instances.vertex_instance) {
        CAOA_FUZZ_ASSERT(g >= -1 && g < static_cast<int>(instances.instances.size()));
      }
    } catch (const caoa::InputError& error) {
      caoa_fuzz::CheckNamesFile(error, path);
    }
  }
  try {
    const caoa::SceneMeta meta = caoa::ReadSceneMeta(path);
    if (meta.axis_alignment) CAOA_FUZZ_ASSERT(meta.axis_alignment->allFinite());
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  return 0;
}
