// The layer rules of docs/architecture.md, checked on the source tree: every library file
// (tests excluded) includes only headers of the folders its layer may use, and only the LibTorch
// folders include torch. A failure names the file, the line and the rule it breaks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "caoa/testing/testing.h"

namespace caoa {
namespace {

namespace fs = std::filesystem;

// Folder -> the folders its library code may include (besides itself). The same table as
// docs/architecture.md; keep the two together.
const std::map<std::string, std::set<std::string>>& AllowedIncludes() {
  static const std::map<std::string, std::set<std::string>> allowed = {
      {"util", {}},
      {"geometry", {"util"}},
      {"io", {"util", "geometry"}},
      {"render", {"util", "geometry"}},
      {"eval", {"util", "geometry", "io"}},
      {"segment", {"util", "geometry", "io"}},
      {"baseline", {"util", "geometry"}},
      {"nn", {"util", "geometry"}},
      {"dataset", {"util", "geometry", "io"}},
      {"capcm", {"util", "geometry", "io", "nn", "dataset"}},
      {"align", {"util", "geometry", "io", "eval", "nn", "dataset"}},
      // The learned instance segmenter (#22): the rule segmenter's types and scoring + nn.
      {"segnet", {"util", "geometry", "io", "segment", "nn"}},
      {"pipeline",
       {"util", "geometry", "io", "render", "eval", "segment", "baseline", "nn", "dataset",
        "capcm", "align", "segnet"}},
      // The simulator generates worlds and synthetic datasets: it writes with io/ and dataset/;
      // caoa_simulate (the `caoa simulate` job) adds the world pictures (render/) and the
      // annotation statistics of world.json (eval/). Nothing below it knows it exists.
      {"sim", {"util", "geometry", "io", "render", "eval", "dataset"}},
      {"exe",
       {"util", "geometry", "io", "render", "eval", "segment", "baseline", "nn", "dataset",
        "capcm", "align", "segnet", "pipeline", "sim"}},
      // The Python module: bindings of the libraries, beside exe/ (never used by it).
      {"pybind",
       {"util", "geometry", "io", "render", "eval", "segment", "baseline", "nn", "dataset",
        "capcm", "align", "segnet", "pipeline", "sim"}},
      // Test helpers (test-only libraries): the tiny world fixture uses the simulator.
      {"testing",
       {"util", "geometry", "io", "render", "eval", "segment", "baseline", "nn", "dataset",
        "capcm", "align", "segnet", "pipeline", "sim"}},
  };
  return allowed;
}

// The folders whose code may include LibTorch (torch/torch.h is slow to compile and heavy to link).
const std::set<std::string>& TorchFolders() {
  static const std::set<std::string> folders = {"nn", "capcm", "align", "segnet", "testing"};
  return folders;
}

bool IsLibraryFile(const fs::path& path) {
  const std::string name = path.filename().string();
  const std::string ext = path.extension().string();
  if (ext != ".h" && ext != ".cc") return false;
  // Tests and test-only headers (`*_test.h`, included by tests only) may use testing/.
  return name.find("_test.cc") == std::string::npos && name.find("_test.h") == std::string::npos;
}

struct Violation {
  std::string file;
  int line = 0;
  std::string text;
};

std::vector<Violation> LayerViolations(const fs::path& source_root) {
  static const std::regex caoa_include(R"(^\s*#\s*include\s+"caoa/([a-z_]+)/)");
  static const std::regex torch_include(R"(^\s*#\s*include\s+<(torch|ATen|c10)/)");
  std::vector<Violation> violations;
  for (const auto& [folder, allowed] : AllowedIncludes()) {
    const fs::path dir = source_root / "src" / "caoa" / folder;
    if (!fs::is_directory(dir)) continue;
    // Subfolders (nn/sparse/) follow their folder's rule.
    for (const fs::directory_entry& entry : fs::recursive_directory_iterator(dir)) {
      if (!entry.is_regular_file() || !IsLibraryFile(entry.path())) continue;
      std::ifstream in(entry.path());
      std::string text;
      for (int line = 1; std::getline(in, text); ++line) {
        std::smatch match;
        const std::string file = (fs::path(folder) / fs::relative(entry.path(), dir)).string();
        if (std::regex_search(text, match, caoa_include)) {
          const std::string used = match[1];
          if (used != folder && allowed.count(used) == 0) {
            violations.push_back({file, line, folder + "/ may not include " + used + "/: " + text});
          }
        } else if (std::regex_search(text, torch_include) && TorchFolders().count(folder) == 0) {
          violations.push_back({file, line, folder + "/ may not include LibTorch: " + text});
        }
      }
    }
  }
  return violations;
}

TEST(Layering, EveryFolderOfTheTreeHasARule) {
  const fs::path root = fs::path(CAOA_SOURCE_DIR) / "src" / "caoa";
  for (const fs::directory_entry& entry : fs::directory_iterator(root)) {
    if (!entry.is_directory()) continue;
    EXPECT_EQ(AllowedIncludes().count(entry.path().filename().string()), 1u)
        << "src/caoa/" << entry.path().filename().string()
        << " has no layer rule (add it here and to docs/architecture.md)";
  }
}

TEST(Layering, LibraryCodeIncludesOnlyTheLayersBelowIt) {
  for (const Violation& violation : LayerViolations(CAOA_SOURCE_DIR)) {
    ADD_FAILURE() << "src/caoa/" << violation.file << ":" << violation.line << ": "
                  << violation.text;
  }
}

TEST(Layering, TheRulesHaveNoCycle) {
  // Depth-first search over the allowed-include graph: a cycle would let two layers use each
  // other, which the table must never allow.
  std::map<std::string, int> state;  // 0 unvisited, 1 on the stack, 2 done.
  std::function<bool(const std::string&)> has_cycle = [&](const std::string& folder) {
    if (state[folder] == 1) return true;
    if (state[folder] == 2) return false;
    state[folder] = 1;
    for (const std::string& used : AllowedIncludes().at(folder)) {
      if (has_cycle(used)) return true;
    }
    state[folder] = 2;
    return false;
  };
  for (const auto& entry : AllowedIncludes()) EXPECT_FALSE(has_cycle(entry.first)) << entry.first;
}

TEST(Layering, ACheckerSeesAForbiddenInclude) {
  // The checker itself: a library file of io/ that includes sim/ is reported with its line.
  ScopedTempDir dir;
  const fs::path root = dir.path();
  fs::create_directories(root / "src" / "caoa" / "io");
  std::ofstream(root / "src" / "caoa" / "io" / "bad.cc")
      << "// A file breaking the rule.\n#include \"caoa/geometry/types.h\"\n"
         "#include \"caoa/sim/world.h\"\n#include <torch/torch.h>\n";
  std::ofstream(root / "src" / "caoa" / "io" / "bad_test.cc") << "#include \"caoa/sim/world.h\"\n";
  const std::vector<Violation> violations = LayerViolations(root);
  ASSERT_EQ(violations.size(), 2u);
  EXPECT_EQ(violations[0].file, "io/bad.cc");
  EXPECT_EQ(violations[0].line, 3);
  EXPECT_EQ(violations[1].line, 4);
}

}  // namespace
}  // namespace caoa
