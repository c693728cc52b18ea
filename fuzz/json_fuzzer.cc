// libFuzzer target: the JSON layer every JSON reader is built on (io/json.h): ReadJsonFile and
// the typed accessors RequireField / RequireString / RequireNumber / RequireInteger /
// RequireVector, applied to whatever the document holds.
#include "caoa/io/json.h"

#include <cmath>

#include "fuzz/fuzz_common.h"

namespace {

void ProbeValue(const caoa::Json& value, const std::string& path, int depth) {
  const auto probe = [&](auto&& accessor) {
    try {
      accessor();
    } catch (const caoa::InputError& error) {
      caoa_fuzz::CheckNamesFile(error, path);
    }
  };
  probe([&] { (void)caoa::RequireString(value, path, "v"); });
  probe([&] { CAOA_FUZZ_ASSERT(std::isfinite(caoa::RequireNumber(value, path, "v"))); });
  probe([&] { (void)caoa::RequireInteger(value, path, "v"); });
  probe([&] { CAOA_FUZZ_ASSERT(caoa::RequireVector<3>(value, path, "v").allFinite()); });
  probe([&] { CAOA_FUZZ_ASSERT(caoa::RequireVector<4>(value, path, "v").allFinite()); });
  probe([&] { (void)caoa::RequireField(value, "trs", path, "v"); });
  if (depth >= 3 || !value.is_structured()) return;
  size_t visited = 0;
  for (const caoa::Json& child : value) {
    if (++visited > 64) break;
    ProbeValue(child, path, depth + 1);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = caoa_fuzz::WriteInput("input.json", data, size);
  try {
    const caoa::Json json = caoa::ReadJsonFile(path);
    ProbeValue(json, path, 0);
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  return 0;
}
