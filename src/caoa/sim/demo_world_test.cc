#include "caoa/sim/demo_world.h"

#include <gtest/gtest.h>

#include "caoa/io/scan2cad.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"

namespace caoa {
namespace {

// The demo's room: named by seed and object count, with that many annotated objects, generated
// once and then reused; bad options name their flag.
TEST(DemoWorld, GeneratesTheRoomOnceAndReusesIt) {
  Progress::SetEnabled(false);
  ScopedTempDir dir;
  DemoWorldOptions options;
  options.work_dir = dir.path();
  options.num_objects = 3;
  options.seed = 11;
  const DemoWorld first = SimulateDemoWorld(options);
  EXPECT_EQ(first.dir, dir.File("world_seed11_3"));
  EXPECT_FALSE(first.cached);
  const std::vector<ScanAnnotation> scans =
      ReadFullAnnotations(JoinPaths(first.dir, "scan2cad/full_annotations.json"));
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].id_scan, "scene9500_00");
  EXPECT_EQ(scans[0].aligned_models.size(), 3u);
  const std::string mesh = JoinPaths(first.dir, "scans/scene9500_00/scene9500_00_vh_clean_2.ply");
  const std::string bytes = ReadFileToString(mesh);
  const DemoWorld again = SimulateDemoWorld(options);
  EXPECT_TRUE(again.cached);
  EXPECT_EQ(again.dir, first.dir);
  EXPECT_EQ(ReadFileToString(mesh), bytes);

  options.num_objects = 41;
  EXPECT_THROW(SimulateDemoWorld(options), InputError);
  options.num_objects = 3;
  options.work_dir.clear();
  EXPECT_THROW(SimulateDemoWorld(options), InputError);
}

}  // namespace
}  // namespace caoa
