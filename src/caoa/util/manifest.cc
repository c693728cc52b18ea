#include "caoa/util/manifest.h"

#include "caoa/util/file.h"
#include "caoa/util/version.h"

namespace caoa {

std::string CommandLine(const std::string& program, int argc, const char* const* argv) {
  std::string command = program;
  for (int i = 0; i < argc; ++i) command += " " + std::string(argv[i]);
  return command;
}

nlohmann::json ManifestProvenance(const std::string& command) {
  return {{"caoa_version", CAOA_VERSION}, {"command", command}};
}

void WriteManifest(const std::string& path, const nlohmann::json& manifest) {
  WriteFileAtomic(path, manifest.dump(1) + "\n");
}

}  // namespace caoa
