// `caoa library import-vox` / `mesh-error` on real pool files (a few .vox taken from the
// tarball of shared/data/real) and on broken ones.
#include "caoa/pipeline/vox_pool.h"

#include <gtest/gtest.h>

#include "caoa/io/cad_library.h"
#include "caoa/io/json.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

// The six pool models whose real OBJ is in shared/data/real/shapenet, and two of shapenet_extra
// that the real scene0000_00 annotates (its S2C file gives their boxes).
const std::vector<std::string>& RealKeys() {
  static const std::vector<std::string> keys = {
      "02747177/85d8a1ad55fa646878725384d6baf445", "03001627/235c8ef29ef5fc5bafd49046c1129780",
      "03001627/2c03bcb2a133ce28bb6caad47eee6580", "03001627/b4371c352f96c4d5a6fee8e2140acec9",
      "03001627/bdc892547cceb2ef34dedfee80b7006", "04379243/142060f848466cad97ef9a13efb5e3f7",
      "03001627/95d082c78ea0b1befe52ffd0e748a1ab", "02933112/225905a8841620d7f6fe1e625c287cfa"};
  return keys;
}

// The .vox files of RealKeys(), unpacked once per test binary (one tar call: xz has to
// decompress the tarball up to each member, ~10 s). "" without the real data.
const std::string& RealVoxRoot() {
  static ScopedTempDir* dir = nullptr;
  static std::string root;
  if (dir != nullptr || RealDataDir().empty()) return root;
  dir = new ScopedTempDir();  // Lives until the process ends.
  std::string members;
  for (const std::string& key : RealKeys()) members += " 'dim32/" + key + ".vox'";
  const CommandResult untar =
      RunShellCommand("tar -xJf '" + RealDataDir() + "/scan2cad_cads/shapenet_vox32.tar.xz' -C '" +
                      dir->path() + "'" + members);
  if (untar.exit_code == 0) root = dir->path();
  EXPECT_EQ(untar.exit_code, 0) << untar.output;
  return root;
}

std::string WriteIndexCsv(const ScopedTempDir& dir, const std::vector<std::string>& keys) {
  std::string csv = "# catid-cad, id-cad\n";
  for (const std::string& key : keys) csv += key.substr(0, 8) + "," + key.substr(9) + "\n";
  WriteTestFile(dir.File("index.csv"), csv);
  return dir.File("index.csv");
}

VoxImportOptions RealImportOptions(const ScopedTempDir& dir) {
  VoxImportOptions options;
  options.vox_root = RealVoxRoot();
  options.index_csv = WriteIndexCsv(dir, RealKeys());
  options.annotations = RealDataDir() + "/s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json";
  options.out = dir.File("pool");
  options.quiet = true;
  return options;
}

TEST(VoxPool, ShardsThenResumeGiveTheWholeIndex) {
  CAOA_REQUIRE_REAL_DATA();
  ASSERT_FALSE(RealVoxRoot().empty());
  ScopedTempDir dir;
  VoxImportOptions options = RealImportOptions(dir);
  options.shard = ParseShard("1/2");
  VoxImportReport report = ImportVoxPool(options);
  EXPECT_EQ(report.pool_models, 8u);
  EXPECT_EQ(report.shard_models, 4u);
  EXPECT_EQ(report.meshed, 4u);
  EXPECT_FALSE(report.index_written);
  EXPECT_FALSE(FileExists(options.out + "/caoa_library.json"));
  options.shard = ParseShard("0/2");
  report = ImportVoxPool(options);
  EXPECT_EQ(report.meshed, 4u);
  EXPECT_EQ(report.estimated_frames, 3u);  // The chair 95d082c7 has a box.
  ASSERT_TRUE(report.index_written) << report.Summary();
  EXPECT_EQ(report.indexed, 8u);
  // Labels from the same annotation: its two models labelled, the six others not.
  EXPECT_EQ(report.labels.labelled, 2);
  EXPECT_EQ(report.labels.unlabelled, 6);
  // scene0000_00 annotates two of them: their frames come from its boxes, the others' are estimated.
  EXPECT_EQ(report.estimated_frames, 3u);  // Of this shard's four (the cabinet has a box).
  const std::vector<CadLibraryEntry> entries = ListCadLibrary(options.out);
  ASSERT_EQ(entries.size(), 8u);
  for (const CadLibraryEntry& entry : entries) {
    EXPECT_TRUE(FileExists(entry.obj_path)) << entry.obj_path;
    EXPECT_EQ(entry.variant, "scan2cad_vox32");
  }
  EXPECT_EQ(entries[0].category, "trashbin");
  // Again, whole: everything kept.
  options.shard = ParseShard("0/1");
  report = ImportVoxPool(options);
  EXPECT_EQ(report.kept, 8u);
  EXPECT_EQ(report.meshed, 0u);
  // Another level: meshed again.
  options.mesh.level_voxels = 0.75;
  report = ImportVoxPool(options);
  EXPECT_EQ(report.meshed, 8u);
}

TEST(VoxPool, MeshesAreWithinOnePointFivePercentOfTheRealMeshes) {
  CAOA_REQUIRE_REAL_DATA();
  ASSERT_FALSE(RealVoxRoot().empty());
  ScopedTempDir dir;
  VoxMeshErrorOptions options;
  options.vox_root = RealVoxRoot();
  options.mesh_roots = {RealDataDir() + "/shapenet", RealDataDir() + "/shapenet_extra"};
  options.annotations = RealDataDir() + "/s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json";
  options.out = dir.File("report");
  // The default 20,000 samples: with fewer, the samples' own spacing adds to the distance (with
  // 5,000 the cabinet 225905a8 measures 1.56% instead of 0.99%).
  const std::vector<VoxMeshError> errors = MeasureVoxMeshErrors(options);
  ASSERT_EQ(errors.size(), RealKeys().size());
  size_t from_annotation = 0;
  for (const VoxMeshError& error : errors) {
    EXPECT_LT(error.chamfer_l1, 0.015 * error.diagonal) << error.key;
    EXPECT_LT(error.box_error, 0.015 * error.diagonal) << error.key;
    from_annotation += error.box_source == "annotation";
  }
  EXPECT_EQ(from_annotation, 2u);
  // The raw shell, half a voxel off the surface, is measurably worse than the projected mesh.
  options.mesh.project_to_surface = false;
  const std::vector<VoxMeshError> raw = MeasureVoxMeshErrors(options);
  double projected_sum = 0.0, raw_sum = 0.0;
  for (size_t i = 0; i < errors.size(); ++i) {
    projected_sum += errors[i].chamfer_l1;
    raw_sum += raw[i].chamfer_l1;
  }
  EXPECT_LT(projected_sum, 0.7 * raw_sum);
  WriteVoxMeshErrors(options, errors);
  EXPECT_EQ(ReadJsonFile(dir.File("report/mesh_error.json")).size(), errors.size());
}

TEST(VoxPool, BrokenVoxIsSkippedAndReportedAndLeftOutOfTheIndex) {
  ScopedTempDir dir;
  CreateDirectories(dir.File("vox/dim32/03001627"));
  WriteTestFile(dir.File("vox/dim32/03001627/aaaa.vox"), "too short");
  VoxGrid grid;
  grid.dims = Eigen::Vector3i::Constant(32);
  grid.voxel_size = 1.0f / 14.0f;
  for (int z = 0; z < 32; ++z)
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x)
        grid.distances.push_back(std::abs(x - 16.0f) / 14.0f);  // The plane x = 16.
  WriteVox(dir.File("vox/dim32/03001627/bbbb.vox"), grid);
  WriteTestFile(dir.File("empty.json"), "[]");
  VoxImportOptions options;
  options.vox_root = dir.File("vox");
  options.annotations = dir.File("empty.json");  // A full_annotations.json without scans.
  options.out = dir.File("pool");
  options.quiet = true;
  const VoxImportReport report = ImportVoxPool(options);
  ASSERT_EQ(report.failed.size(), 1u);
  EXPECT_NE(report.failed[0].find("aaaa.vox"), std::string::npos) << report.failed[0];
  EXPECT_EQ(report.estimated_frames, 2u);
  ASSERT_TRUE(report.index_written);
  const std::vector<CadLibraryEntry> entries = ListCadLibrary(options.out);
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].model_id, "bbbb");
}

TEST(VoxPool, BadOptionsAndIndexNameTheProblem) {
  ScopedTempDir dir;
  VoxImportOptions options;
  EXPECT_THROW(options.Check(), InputError);
  options.vox_root = dir.File("missing");
  options.out = dir.File("pool");
  options.annotations = dir.File("a.json");
  try {
    ListVoxPool(options.vox_root, "");
    ADD_FAILURE();
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("missing"), std::string::npos);
  }
  CreateDirectories(dir.File("vox/dim32/03001627"));
  WriteTestFile(dir.File("bad.csv"), "# header\n03001627;abc\n");
  EXPECT_THROW(ListVoxPool(dir.File("vox"), dir.File("bad.csv")), InputError);
  WriteTestFile(dir.File("absent.csv"), "03001627,abc\n");
  try {
    ListVoxPool(dir.File("vox"), dir.File("absent.csv"));
    ADD_FAILURE();
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("abc.vox not found"), std::string::npos)
        << error.what();
  }
  EXPECT_THROW(ReadCadBoxes(dir.File("no_annotations.json")), InputError);
}

}  // namespace
}  // namespace caoa
