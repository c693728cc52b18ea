// Where the shipped models are found (shipped_models.h): $CAOA_MODELS / $CAOA_SEGMENTER first and
// then only they, else an installed share/caoa/models beside the binary, else the source tree;
// none found is an InputError naming every place searched. The installed layout itself is
// checked by tests/install/run_install_test.sh (CTest caoa_install_test).
#include "caoa/pipeline/shipped_models.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

// Sets (or with nullptr unsets) an environment variable for the scope, restoring it after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) {
      had_ = true;
      old_ = old;
    }
    if (value == nullptr) {
      unsetenv(name);
    } else {
      setenv(name, value, 1);
    }
  }
  ~ScopedEnv() {
    if (had_) {
      setenv(name_, old_.c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  bool had_ = false;
  std::string old_;
};

std::string InstalledBesideThisBinary(const std::string& inside) {
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe");
  return (exe.parent_path().parent_path() / "share/caoa/models" / inside).lexically_normal();
}

std::string SourceTree(const std::string& inside) {
  return (std::filesystem::path(CAOA_SOURCE_DIR) / "models" / inside).lexically_normal();
}

TEST(ShippedModels, WithoutEnvironmentInstalledFirstThenSourceTree) {
  const ScopedEnv models("CAOA_MODELS", nullptr), segmenter("CAOA_SEGMENTER", nullptr);
  const std::vector<std::string> weights = ModelsDirCandidates();
  ASSERT_GE(weights.size(), 2u);
  EXPECT_EQ(weights.front(), InstalledBesideThisBinary("caoa"));
  EXPECT_EQ(weights.back(), SourceTree("caoa"));
  const std::vector<std::string> segmenters = SegmenterCandidates();
  ASSERT_EQ(segmenters.size(), weights.size());
  EXPECT_EQ(segmenters.front(), InstalledBesideThisBinary("segmenter/segmenter.json"));
  EXPECT_EQ(segmenters.back(), SourceTree("segmenter/segmenter.json"));
  // The test binary is in the build tree, where nothing is installed: the source tree's models.
  ASSERT_FALSE(DirectoryExists(weights.front()));
  EXPECT_EQ(FindModelsDir(), SourceTree("caoa"));
  EXPECT_EQ(DefaultModelsDir(), SourceTree("caoa"));
  EXPECT_TRUE(FileExists(JoinPaths(DefaultModelsDir(), "ocam.pt")));
  EXPECT_EQ(DefaultSegmenterPath(), SourceTree("segmenter/segmenter.json"));
}

TEST(ShippedModels, EnvironmentWinsAndIsTheOnlyPlace) {
  ScopedTempDir dir;
  CreateDirectories(dir.File("weights"));
  WriteTestFile(dir.File("seg.json"), "{}");
  const ScopedEnv models("CAOA_MODELS", dir.File("weights").c_str());
  const ScopedEnv segmenter("CAOA_SEGMENTER", dir.File("seg.json").c_str());
  EXPECT_EQ(ModelsDirCandidates(), std::vector<std::string>{dir.File("weights")});
  EXPECT_EQ(DefaultModelsDir(), dir.File("weights"));
  EXPECT_EQ(DefaultSegmenterPath(), dir.File("seg.json"));
}

TEST(ShippedModels, SegmenterNamesPickTheLearnedOrTheRuleModel) {
  ScopedTempDir dir;
  WriteTestFile(dir.File("segmenter.json"), "{}");
  const ScopedEnv segmenter("CAOA_SEGMENTER", dir.File("segmenter.json").c_str());
  EXPECT_EQ(ResolveSegmenterName("rules"), dir.File("segmenter.json"));
  EXPECT_EQ(ResolveSegmenterName(""), dir.File("segmenter.json"));  // No learned one yet.
  EXPECT_THROW(ResolveSegmenterName("learned"), InputError);
  EXPECT_EQ(ResolveSegmenterName("some/model.pt"), "some/model.pt");
  WriteTestFile(dir.File(kLearnedSegmenterFile), "x");
  EXPECT_EQ(ResolveSegmenterName(""), dir.File(kLearnedSegmenterFile));
  EXPECT_EQ(ResolveSegmenterName("learned"), dir.File(kLearnedSegmenterFile));
  EXPECT_EQ(ResolveSegmenterName("rules"), dir.File("segmenter.json"));
}

TEST(ShippedModels, NoneFoundNamesEveryPlaceSearched) {
  ScopedTempDir dir;
  const std::string missing = dir.File("no-such-models");
  const ScopedEnv models("CAOA_MODELS", missing.c_str());
  const ScopedEnv segmenter("CAOA_SEGMENTER", dir.File("no-such-segmenter.json").c_str());
  EXPECT_EQ(FindModelsDir(), "");
  EXPECT_EQ(FindSegmenterPath(), "");
  try {
    DefaultModelsDir();
    FAIL() << "no InputError";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("shipped models"), std::string::npos) << message;
    EXPECT_NE(message.find("$CAOA_MODELS = " + missing), std::string::npos) << message;
    EXPECT_NE(message.find("--models"), std::string::npos) << message;
  }
  EXPECT_THROW(DefaultSegmenterPath(), InputError);
  // An empty variable counts as unset: the usual places are searched.
  const ScopedEnv empty("CAOA_MODELS", "");
  EXPECT_EQ(ModelsDirCandidates().back(), SourceTree("caoa"));
}

}  // namespace
}  // namespace caoa
