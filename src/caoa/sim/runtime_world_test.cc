#include "caoa/sim/runtime_world.h"

#include <gtest/gtest.h>

#include <string>

#include "caoa/testing/testing.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

TEST(RuntimeWorld, TheTableRowsAreThePapers) {
  EXPECT_EQ(DefaultRuntimeObjectCounts(), (std::vector<int>{7, 16, 20}));
}

TEST(RuntimeWorld, ACompleteWorldIsKeptAsItIs) {
  ScopedTempDir work;
  WriteTestFile(work.File("runtime_world_7/scan2cad/full_annotations.json"), "[]");
  EXPECT_EQ(EnsureRuntimeWorld(work.path(), 7), work.File("runtime_world_7"));
  // Not regenerated: no scans were written beside the existing annotations.
  EXPECT_FALSE(DirectoryExists(work.File("runtime_world_7/scans")));
  EXPECT_EQ(ReadFileToString(work.File("runtime_world_7/scan2cad/full_annotations.json")), "[]");
}

}  // namespace
}  // namespace caoa
