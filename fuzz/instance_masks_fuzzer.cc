// libFuzzer target: the ScanNet benchmark instance-prediction reader (io/instance_masks.h).
// Input layout: 2 bytes of vertex count (little endian, modulo 4096), then the list file
// ("<mask file> <label id> <confidence>" lines), a NUL byte, and the bytes of mask file "m.txt"
// (which the list may name). The mask is also read on its own with ReadInstanceMask.
#include "caoa/io/instance_masks.h"

#include <cstring>

#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const size_t num_vertices = (data[0] | (data[1] << 8)) % 4096;
  data += 2;
  size -= 2;
  const uint8_t* nul = static_cast<const uint8_t*>(std::memchr(data, 0, size));
  const size_t list_size = nul ? static_cast<size_t>(nul - data) : size;
  const std::string list_path = caoa_fuzz::WriteInput("list.txt", data, list_size);
  const std::string mask_path = caoa_fuzz::WriteInput(
      "m.txt", nul ? nul + 1 : data + size, nul ? size - list_size - 1 : 0);
  const auto check_mask = [num_vertices](const std::vector<int>& vertices) {
    for (size_t i = 0; i < vertices.size(); ++i) {
      CAOA_FUZZ_ASSERT(vertices[i] >= 0 && static_cast<size_t>(vertices[i]) < num_vertices);
      CAOA_FUZZ_ASSERT(i == 0 || vertices[i] > vertices[i - 1]);
    }
  };
  try {
    check_mask(caoa::ReadInstanceMask(mask_path, num_vertices));
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, mask_path);
  }
  try {
    for (const caoa::PredictedInstance& instance :
         caoa::ReadInstancePredictions(list_path, num_vertices)) {
      check_mask(instance.vertices);
    }
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, caoa_fuzz::TempDir());
  }
  return 0;
}
