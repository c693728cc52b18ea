// libFuzzer target: the CAD library index `<root>/caoa_library.json` (src/caoa/io), read by
// ListCadLibrary, and LoadCadModel on every entry it accepts. The root holds one real model,
// 03001627/m0/models/model_normalized.obj (a tetrahedron), so that valid indexes can name it.
#include "caoa/io/cad_library.h"

#include <sys/stat.h>

#include "fuzz/fuzz_common.h"

namespace {

const std::string& Root() {
  static const std::string root = [] {
    const std::string root = caoa_fuzz::TempPath("library");
    std::string dir = root;
    for (const char* part : {"", "/03001627", "/m0", "/models"}) {
      dir += part;
      mkdir(dir.c_str(), 0755);
    }
    const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
    caoa_fuzz::WriteBytes(dir + "/model_normalized.obj",
                          reinterpret_cast<const uint8_t*>(obj.data()), obj.size());
    return root;
  }();
  return root;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& root = Root();
  const std::string path = root + "/caoa_library.json";
  caoa_fuzz::WriteBytes(path, data, size);
  try {
    for (const caoa::CadLibraryEntry& entry : caoa::ListCadLibrary(root)) {
      CAOA_FUZZ_ASSERT(entry.split == "train" || entry.split == "val" || entry.split == "test");
      CAOA_FUZZ_ASSERT(entry.appearances >= 0 && entry.conflicts >= 0 &&
                       entry.conflicts <= entry.appearances);
      const caoa::CadModel model = caoa::LoadCadModel(entry);
      model.mesh.Check();
    }
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, root);
  }
  return 0;
}
