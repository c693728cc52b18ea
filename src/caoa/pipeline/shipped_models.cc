#include "caoa/pipeline/shipped_models.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "caoa/util/check.h"
#include "caoa/util/file.h"

// Set by pipeline/CMakeLists.txt to the source tree's models/ folder; the fallback is relative to
// the working directory.
#ifndef CAOA_SOURCE_MODELS_DIR
#define CAOA_SOURCE_MODELS_DIR "models"
#endif

namespace caoa {

namespace {

namespace fs = std::filesystem;

constexpr char kInstalledModels[] = "share/caoa/models";
constexpr char kWeights[] = "caoa";
constexpr char kSegmenter[] = "segmenter/segmenter.json";

std::string Env(const char* name) {
  const char* value = std::getenv(name);
  return value == nullptr ? "" : value;
}

// The folder of the running executable (/proc/self/exe), "" when unknown.
fs::path ExecutableDir() {
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  return error ? fs::path() : exe.parent_path();
}

// The folder of the file this code was loaded from (the executable, or a shared object such as
// the Python module), "" when unknown.
fs::path LoadedFromDir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&ModelsDirCandidates), &info) == 0 ||
      info.dli_fname == nullptr || *info.dli_fname == '\0') {
    return {};
  }
  std::error_code error;
  const fs::path file = fs::canonical(info.dli_fname, error);
  return error ? fs::path() : file.parent_path();
}

// The models folders searched after the environment: installed, then the source tree.
std::vector<std::string> ModelsRoots() {
  std::vector<std::string> roots;
  auto add = [&roots](const fs::path& path) {
    const std::string text = path.lexically_normal().string();
    for (const std::string& root : roots) {
      if (root == text) return;
    }
    roots.push_back(text);
  };
  // Code loaded from a shared object (the Python module in <prefix>/lib/python3/dist-packages):
  // that file's folder's parents first, since the running program (python3) may be elsewhere.
  const fs::path bin = ExecutableDir();
  if (fs::path dir = LoadedFromDir(); !dir.empty() && dir != bin) {
    for (int up = 1; up <= 3 && dir.has_parent_path() && dir != dir.root_path(); ++up) {
      dir = dir.parent_path();
      add(dir / kInstalledModels);
    }
  }
  if (!bin.empty()) add(bin.parent_path() / kInstalledModels);
  add(CAOA_SOURCE_MODELS_DIR);
  return roots;
}

std::vector<std::string> Candidates(const char* env, const char* inside) {
  if (const std::string value = Env(env); !value.empty()) return {value};
  std::vector<std::string> candidates;
  for (const std::string& root : ModelsRoots()) candidates.push_back(JoinPaths(root, inside));
  return candidates;
}

std::string FirstExisting(const std::vector<std::string>& candidates, bool folder) {
  for (const std::string& path : candidates) {
    if (folder ? DirectoryExists(path) : FileExists(path)) return path;
  }
  return "";
}

[[noreturn]] void ThrowNotFound(const char* what, const char* env, const char* option,
                                const std::vector<std::string>& searched) {
  std::string list;
  for (const std::string& path : searched) list += (list.empty() ? "" : ", ") + path;
  const bool from_env = !Env(env).empty();
  throw InputError(what, std::string("not found; searched ") +
                             (from_env ? std::string("$") + env + " = " : "") + list +
                             (from_env ? "" : std::string(" ($") + env + " is unset)") + "; set " +
                             env + " or pass " + option);
}

}  // namespace

std::vector<std::string> ModelsDirCandidates() { return Candidates("CAOA_MODELS", kWeights); }

std::vector<std::string> SegmenterCandidates() { return Candidates("CAOA_SEGMENTER", kSegmenter); }

std::string FindModelsDir() { return FirstExisting(ModelsDirCandidates(), /*folder=*/true); }

std::string FindSegmenterPath() { return FirstExisting(SegmenterCandidates(), /*folder=*/false); }

std::string DefaultModelsDir() {
  const std::vector<std::string> searched = ModelsDirCandidates();
  const std::string found = FirstExisting(searched, /*folder=*/true);
  if (found.empty()) ThrowNotFound("shipped models", "CAOA_MODELS", "--models", searched);
  return found;
}

std::string DefaultSegmenterPath() {
  const std::vector<std::string> searched = SegmenterCandidates();
  const std::string found = FirstExisting(searched, /*folder=*/false);
  if (found.empty()) ThrowNotFound("shipped segmenter", "CAOA_SEGMENTER", "--segmenter", searched);
  return found;
}

std::string ResolveSegmenterName(const std::string& name) {
  if (name != "" && name != "learned" && name != "rules") return name;
  if (name == "rules") return DefaultSegmenterPath();
  const std::string rules = FindSegmenterPath();
  const std::string learned = rules.empty() ? "" : JoinPaths(Dirname(rules), kLearnedSegmenterFile);
  if (name == "learned") {
    CAOA_CHECK_INPUT(!learned.empty() && FileExists(learned), "shipped learned segmenter",
                     "not found beside the shipped rule segmenter ("
                         << (rules.empty() ? std::string("none found") : rules)
                         << "); pass --segmenter <file>");
    return learned;
  }
  if (!learned.empty() && FileExists(learned)) return learned;
  return DefaultSegmenterPath();
}

}  // namespace caoa
