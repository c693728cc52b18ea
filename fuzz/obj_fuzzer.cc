// libFuzzer target: the Wavefront OBJ reader (ShapeNet model_normalized.obj).
#include "caoa/io/obj.h"

#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = caoa_fuzz::WriteInput("input.obj", data, size);
  try {
    const caoa::TriangleMesh mesh = caoa::ReadObj(path);
    mesh.Check();  // Throws caoa::Error (a crash here) on bad indices or non-finite vertices.
    CAOA_FUZZ_ASSERT(mesh.NumVertices() > 0);
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  return 0;
}
