// libFuzzer target: the NumPy .npy reader (ScanNet labelled point exports).
#include "caoa/io/npy.h"

#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = caoa_fuzz::WriteInput("input.npy", data, size);
  try {
    const caoa::NpyArray array = caoa::ReadNpy(path);
    CAOA_FUZZ_ASSERT(array.ItemSize() > 0);
    CAOA_FUZZ_ASSERT(array.data.size() ==
                     static_cast<size_t>(array.NumElements()) * array.ItemSize());
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  return 0;
}
