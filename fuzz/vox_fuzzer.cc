// libFuzzer target: the Scan2CAD .vox distance-field reader (the real CAD pool).
#include "caoa/io/vox.h"

#include <cmath>

#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = caoa_fuzz::WriteInput("input.vox", data, size);
  try {
    const caoa::VoxGrid grid = caoa::ReadVox(path);
    const size_t count = static_cast<size_t>(grid.dims.x()) * grid.dims.y() * grid.dims.z();
    CAOA_FUZZ_ASSERT(grid.distances.size() == count);
    CAOA_FUZZ_ASSERT(grid.probabilities.empty() || grid.probabilities.size() == count);
    CAOA_FUZZ_ASSERT(std::isfinite(grid.voxel_size) && grid.voxel_size > 0.0f);
    for (float d : grid.distances) CAOA_FUZZ_ASSERT(std::isfinite(d));
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  return 0;
}
