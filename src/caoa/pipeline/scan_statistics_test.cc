// `caoa scan-stats` on a one-scene simulated world (its truth is known: masks follow the objects,
// the CAD models are the ones that were scanned) and on the real scene0000_00 with the three of its
// models whose real meshes are in ../shared/data/real (skipped when absent), and its refusals.
#include "caoa/pipeline/scan_statistics.h"

#include <gtest/gtest.h>

#include "caoa/sim/world.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

class SimulatedScanStatistics : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScopedTempDir();
    WorldOptions world = NamedWorld("tiny", dir_->File("world"));
    world.num_scenes = 1;
    world.scan.num_frames = 30;
    GenerateWorld(world);
    FinalizeWorld(world.out_dir);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static ScanStatisticsOptions Options(const std::string& out) {
    ScanStatisticsOptions options;
    const std::string world = dir_->File("world");
    options.scans = ListDirectories(JoinPaths(world, "scans"));
    options.annotations = JoinPaths(world, "s2c_completion/per_scene");
    options.library = JoinPaths(world, "shapenet");
    options.out_dir = dir_->File(out);
    options.label = "tiny";
    return options;
  }
  static ScopedTempDir* dir_;
};
ScopedTempDir* SimulatedScanStatistics::dir_ = nullptr;

TEST_F(SimulatedScanStatistics, MasksLieOnTheirModelsAndTheModelsAreSeen) {
  const ScanStatisticsOptions options = Options("stats");
  const ScanStatisticsReport report = RunScanStatisticsJob(options);
  const ScanStatistics& s = report.statistics;
  ASSERT_EQ(s.scans.size(), 1u);
  ASSERT_FALSE(s.models.empty());
  EXPECT_EQ(s.scans[0].annotated_models, static_cast<int>(s.models.size()));
  EXPECT_GT(s.scans[0].vertices_per_m2, 100.0);
  EXPECT_GT(s.scans[0].mean_vertex_spacing_m, 0.005);
  EXPECT_LT(s.scans[0].mean_vertex_spacing_m, 0.06);
  EXPECT_GT(s.scans[0].segments, 1);
  int with_mask = 0;
  for (const ModelStatistics& m : s.models) {
    ASSERT_TRUE(m.has_mesh) << m.model;
    ASSERT_EQ(m.observed_share.size(), 2u);
    // A larger tolerance never sees less.
    EXPECT_LE(m.observed_share[0], m.observed_share[1]);
    EXPECT_GE(m.observed_share[0], 0.0);
    EXPECT_LE(m.observed_share[1], 1.0);
    if (m.mask_vertices == 0) continue;
    ++with_mask;
    // The simulator's instances are its objects: its masks lie on their models (TSDF noise only)
    // and leak nowhere (its segments never cross objects).
    EXPECT_LT(m.mask_distance_median_m, 0.02) << m.model;
    EXPECT_LT(m.mask_off_cad_share, 0.1) << m.model;
    EXPECT_GT(m.observed_share[1], 0.2) << m.model;
    EXPECT_GE(m.context_unannotated_share, 0.0);
    EXPECT_LE(m.context_unannotated_share, 1.0);
  }
  EXPECT_GT(with_mask, 0);

  // The files, and the table beside itself: every ratio is 1.
  const Json json = ReadJsonFile(report.json_path);
  EXPECT_EQ(json.at("models").size(), s.models.size());
  EXPECT_EQ(json.at("summary").at("observed_share_5cm").at("count").get<int>(),
            static_cast<int>(s.models.size()));
  ScanStatisticsOptions compared = Options("compared");
  compared.reference = report.json_path;
  const ScanStatisticsReport again = RunScanStatisticsJob(compared);
  const std::string table = ReadFileToString(again.markdown_path);
  EXPECT_NE(table.find("| observed_share_5cm |"), std::string::npos) << table;
  EXPECT_EQ(table.find("| no |"), std::string::npos) << table;
}

TEST_F(SimulatedScanStatistics, RefusesBadInput) {
  ScanStatisticsOptions options = Options("bad");
  options.scans = {dir_->File("no_such_scan")};
  EXPECT_THROW(options.Check(), InputError);
  options = Options("bad");
  options.observed_tolerances_m = {0.0};
  EXPECT_THROW(options.Check(), InputError);
  // A reference that is not a statistics.json: refused, naming it, before anything is written.
  options = Options("bad_reference");
  options.reference = dir_->File("not_statistics.json");
  WriteTestFile(options.reference, R"({"label": "x"})");
  try {
    RunScanStatisticsJob(options);
    FAIL() << "expected an InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("not_statistics.json"), std::string::npos);
  }
  EXPECT_FALSE(FileExists(JoinPaths(options.out_dir, "statistics.json")));
  // A scan the annotations do not hold: one scan alone fails naming the annotation path.
  options = Options("bad");
  const std::string empty_annotation = dir_->File("other.json");
  WriteTestFile(empty_annotation,
                R"({"id_scan": "scene4242_00", "trs": {"translation": [0, 0, 0],
                    "rotation": [1, 0, 0, 0], "scale": [1, 1, 1]}, "aligned_models": []})");
  options.annotations = empty_annotation;
  try {
    RunScanStatisticsJob(options);
    FAIL() << "expected an InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(empty_annotation), std::string::npos) << error.what();
  }
}

// The real scene0000_00 with a library of the three of its 27 models whose real meshes are here.
TEST(RealScanStatistics, Scene0000_00) {
  CAOA_REQUIRE_REAL_DATA();
  const ScopedTempDir dir;
  const std::string real = RealDataDir();
  const char* models[] = {"02933112/225905a8841620d7f6fe1e625c287cfa",
                          "04379243/843713faa2ee00cba5d9ad16964840ab",
                          "03001627/95d082c78ea0b1befe52ffd0e748a1ab"};
  for (const char* model : models) {
    const std::string target = JoinPaths(dir.File("library"), model);
    CreateDirectories(Dirname(target));
    ASSERT_EQ(RunShellCommand("ln -s '" + JoinPaths(real, std::string("shapenet_extra/") + model) +
                              "' '" + target + "'")
                  .exit_code,
              0);
  }
  ScanStatisticsOptions options;
  options.scans = {JoinPaths(real, "scannet/scene0000_00")};
  options.annotations =
      JoinPaths(real, "s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json");
  options.library = dir.File("library");
  options.out_dir = dir.File("out");
  const ScanStatistics s = RunScanStatisticsJob(options).statistics;
  ASSERT_EQ(s.scans.size(), 1u);
  const ScanStatisticsOne& scan = s.scans[0];
  EXPECT_EQ(scan.vertices, 81369);  // The data README's count.
  EXPECT_EQ(scan.annotated_models, 27);
  EXPECT_EQ(scan.models_with_mesh, 3);
  EXPECT_GE(scan.models_with_mask, 21);  // 21 carry an instance id.
  EXPECT_EQ(scan.instances, 55);         // segGroups of its aggregation.
  EXPECT_GT(scan.unmodelled_instances, 10);
  // The ScanOptions comment measured 3.0 cm mean spacing on this mesh.
  EXPECT_NEAR(scan.mean_vertex_spacing_m, 0.030, 0.006);
  for (const ModelStatistics& m : s.models) {
    if (!m.has_mesh) continue;
    EXPECT_GT(m.observed_share[1], 0.1) << m.model;
    EXPECT_LT(m.observed_share[1], 1.0) << m.model;
    if (m.mask_vertices > 0) EXPECT_LT(m.mask_distance_median_m, 0.1) << m.model;
  }
}

}  // namespace
}  // namespace caoa
