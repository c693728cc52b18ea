// `caoa benchmark`'s world and library resolution: a procedural world's own shapenet/, a ScanNet
// twin's pool named by its world.json, an explicit --library, and the errors for each miss.
#include "caoa/pipeline/benchmark.h"

#include <gtest/gtest.h>

#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

// A world folder with what Check() looks at: scans/ and scan2cad/full_annotations.json.
BenchmarkRunOptions WorldOptions(const ScopedTempDir& dir, const std::string& world) {
  const std::string world_dir = dir.File(world);
  CreateDirectories(JoinPaths(world_dir, "scans"));
  WriteTestFile(JoinPaths(world_dir, "scan2cad/full_annotations.json"), "[]");
  CreateDirectories(dir.File("models"));
  BenchmarkRunOptions options;
  options.world_dir = world_dir;
  options.models_dir = dir.File("models");
  options.work_dir = dir.File("work");
  options.docs_dir = dir.File("docs");
  return options;
}

std::string CheckError(const BenchmarkRunOptions& options) {
  try {
    options.Check();
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(BenchmarkOptions, AProceduralWorldUsesItsOwnShapeNetFolder) {
  ScopedTempDir dir;
  BenchmarkRunOptions options = WorldOptions(dir, "val");
  CreateDirectories(dir.File("val/shapenet"));
  EXPECT_EQ(options.LibraryDir(), dir.File("val/shapenet"));
  EXPECT_FALSE(options.IsTwinWorld());
  EXPECT_NO_THROW(options.Check());
}

TEST(BenchmarkOptions, ATwinWorldUsesThePoolItsWorldRecordNames) {
  ScopedTempDir dir;
  BenchmarkRunOptions options = WorldOptions(dir, "twin_val");
  WriteTestFile(dir.File("twin_val/world.json"),
                "{\"name\": \"twin\", \"library\": \"" + dir.File("pool") + "\"}");
  EXPECT_TRUE(options.IsTwinWorld());
  EXPECT_EQ(options.LibraryDir(), dir.File("pool"));
  // The pool is not there yet: the error names it.
  EXPECT_NE(CheckError(options).find(dir.File("pool")), std::string::npos) << CheckError(options);
  CreateDirectories(dir.File("pool"));
  EXPECT_NO_THROW(options.Check());
}

TEST(BenchmarkOptions, AnExplicitLibraryWinsAndAMissingOneIsNamed) {
  ScopedTempDir dir;
  BenchmarkRunOptions options = WorldOptions(dir, "val");
  CreateDirectories(dir.File("val/shapenet"));
  options.library_dir = dir.File("elsewhere");
  EXPECT_EQ(options.LibraryDir(), dir.File("elsewhere"));
  const std::string error = CheckError(options);
  EXPECT_NE(error.find("elsewhere"), std::string::npos) << error;
  EXPECT_NE(error.find("CAD library folder not found"), std::string::npos) << error;
}

TEST(BenchmarkOptions, AWorldWithoutLibraryOrRecordAsksForOne) {
  ScopedTempDir dir;
  const BenchmarkRunOptions options = WorldOptions(dir, "bare");
  const std::string error = CheckError(options);
  EXPECT_NE(error.find("give --library"), std::string::npos) << error;
}

TEST(BenchmarkOptions, AMalformedWorldRecordIsAnInputErrorNamingIt) {
  ScopedTempDir dir;
  const BenchmarkRunOptions options = WorldOptions(dir, "bad");
  WriteTestFile(dir.File("bad/world.json"), "{not json");
  const std::string error = CheckError(options);
  EXPECT_NE(error.find("world.json"), std::string::npos) << error;
}

}  // namespace
}  // namespace caoa
