#include "caoa/sim/twin_world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

#include <Eigen/Geometry>

#include "caoa/io/json.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/sim/simulate_job.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

// Scan2CAD's world: the raw frame turned Y up, with an offset (as the real files).
Pose9 WorldFromScan() {
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
  return Pose9(Eigen::Vector3d(-2.0, -1.0, 3.0), turn, Eigen::Vector3d::Ones());
}

// A model standing upright at raw-frame position (x, y) on a floor at z = floor_z, turned by
// `yaw` about the vertical, scaled to `size` (metres, CAD x / y / z).
AlignedModel Place(const CadModel& model, double x, double y, double floor_z, double yaw,
                   const Eigen::Vector3d& size, int instance_id) {
  const Eigen::Vector3d scale = size.cwiseQuotient(2 * model.bbox_half_extent.cast<double>());
  // raw_from_cad = T * Rz(yaw) * Rx(90 deg) * S: CAD +Y up becomes raw +Z.
  Eigen::Matrix4d raw_from_cad = Eigen::Matrix4d::Identity();
  raw_from_cad.topLeftCorner<3, 3>() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()))
                                           .toRotationMatrix() *
                                       scale.asDiagonal();
  const Eigen::Vector3d bottom_center =
      (raw_from_cad *
       (model.bbox_center.cast<double>() - Eigen::Vector3d(0, model.bbox_half_extent.y(), 0))
           .homogeneous())
          .head<3>();
  raw_from_cad.topRightCorner<3, 1>() = Eigen::Vector3d(x, y, floor_z) - bottom_center;
  AlignedModel aligned;
  aligned.catid_cad = model.synset;
  aligned.id_cad = model.model_id;
  aligned.world_from_cad = Pose9::FromMatrix(WorldFromScan().Matrix() * raw_from_cad);
  aligned.bbox = model.bbox_half_extent.cast<double>();
  aligned.center = model.bbox_center.cast<double>();
  aligned.scannet_instance_id = instance_id;
  return aligned;
}

class TwinWorldTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Progress::SetEnabled(false);
    chair_ = GenerateCadModel("chair", 11);
    table_ = GenerateCadModel("table", 12);
    cabinet_ = GenerateCadModel("cabinet", 13);
    WriteCadLibrary(dir_.File("library"), {chair_, table_, cabinet_});
    CreateDirectories(dir_.File("s2c"));
    // scene0001_00: a chair pushed against a table (they touch), a cabinet against what becomes
    // a wall, the chair without an instance id; the real numbering skips id 0 (an instance
    // without a model precedes the table).
    ScanAnnotation a;
    a.id_scan = "scene0001_00";
    a.world_from_scan = WorldFromScan();
    const double yaw = 0.3;  // The layout is turned against the raw axes.
    const Eigen::Vector2d dx(std::cos(yaw), std::sin(yaw)), dy(-std::sin(yaw), std::cos(yaw));
    auto at = [&](double u, double v) -> Eigen::Vector2d {
      return Eigen::Vector2d(1.0, 2.0) + u * dx + v * dy;
    };
    a.aligned_models = {
        Place(table_, at(0, 0).x(), at(0, 0).y(), 0.02, yaw, {1.2, 0.75, 0.7}, 1),
        Place(chair_, at(0, -0.55).x(), at(0, -0.55).y(), 0.02, yaw, {0.5, 0.85, 0.5}, -1),
        Place(cabinet_, at(1.6, 0).x(), at(1.6, 0).y(), 0.02, yaw + M_PI / 2, {0.8, 0.9, 0.45}, 2)};
    WriteS2cScene(S2cFile("scene0001_00"), a);
    // scene0002_00: two models.
    ScanAnnotation b = a;
    b.id_scan = "scene0002_00";
    b.aligned_models = {Place(cabinet_, 0.5, 0.5, 0.0, 0.0, {0.8, 0.9, 0.45}, 0),
                        Place(chair_, 1.5, 0.6, 0.0, 1.0, {0.5, 0.85, 0.5}, 1)};
    WriteS2cScene(S2cFile("scene0002_00"), b);
    options_.deviation = TwinDeviationOptions::Off();  // Exact models unless a test deviates.
    options_.library_dir = dir_.File("library");
    options_.s2c_dir = dir_.File("s2c");
    options_.split = "all";
    options_.min_frames = options_.max_frames = 24;
    options_.scan.frame_stride_px = 4;
    for (const CadLibraryEntry& e : ListCadLibrary(dir_.File("library"))) index_[e.Key()] = e;
  }
  std::string S2cFile(const std::string& id) const {
    return dir_.File("s2c/s2c_v2_completion_" + id + ".json");
  }

  ScopedTempDir dir_;
  CadModel chair_, table_, cabinet_;
  TwinWorldOptions options_;
  std::map<std::string, CadLibraryEntry> index_;
};

TEST_F(TwinWorldTest, PlacesTheRealModelsAtTheirPosesInTheRawFrame) {
  const TwinLayout layout = BuildTwinLayout(S2cFile("scene0001_00"), index_, options_, 5);
  ASSERT_EQ(layout.skip_reason, "");
  ASSERT_EQ(layout.num_models, 3);
  EXPECT_EQ(layout.ids_needed, 3);
  const Eigen::Matrix4d raw_from_world = layout.real.world_from_scan.InverseMatrix();
  for (int m = 0; m < 3; ++m) {
    const Eigen::Matrix4d expected =
        raw_from_world * layout.real.aligned_models[m].world_from_cad.Matrix();
    const Eigen::Matrix4d twin = layout.raw_from_room * layout.room.objects[m].room_from_cad;
    EXPECT_LT((twin - expected).cwiseAbs().maxCoeff(), 1e-9) << "model " << m;
    EXPECT_TRUE(layout.room.objects[m].annotated);
  }
  // The room's axes follow the layout (turned by 0.3 rad, modulo 90 degrees).
  const Eigen::Vector3d room_x = layout.raw_from_room.topLeftCorner<3, 3>().col(0);
  EXPECT_NEAR(std::remainder(std::atan2(room_x.y(), room_x.x()) - 0.3, M_PI / 2), 0.0, 1e-6);
  // Floor at the lowest model bottom; with the minimum room size out of the way, the walls stand
  // wall_padding_m beyond the outermost model corners on every side.
  TwinWorldOptions tight = options_;
  tight.min_room_side_m = 0.5;
  const TwinLayout fitted = BuildTwinLayout(S2cFile("scene0001_00"), index_, tight, 5);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (int m = 0; m < 3; ++m) {
    const CadModel& model = fitted.models[m];
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d h = model.bbox_half_extent.cast<double>();
      const Eigen::Vector3d local(k & 1 ? h.x() : -h.x(), k & 2 ? h.y() : -h.y(),
                                  k & 4 ? h.z() : -h.z());
      const Eigen::Vector3d c = (fitted.room.objects[m].room_from_cad *
                                 (model.bbox_center.cast<double>() + local).homogeneous())
                                    .head<3>();
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
  }
  EXPECT_NEAR(lo.z(), 0.0, 1e-9);
  EXPECT_NEAR(lo.x(), tight.wall_padding_m, 1e-6);
  EXPECT_NEAR(lo.y(), tight.wall_padding_m, 1e-6);
  EXPECT_NEAR(hi.x(), fitted.room.interior.max.x() - tight.wall_padding_m, 1e-5);
  EXPECT_NEAR(hi.y(), fitted.room.interior.max.y() - tight.wall_padding_m, 1e-5);
  EXPECT_EQ(fitted.room.walls.size(), 4u);
  // Clutter at the measured rate, and at least the one instance the real numbering skips.
  EXPECT_EQ(layout.clutter_planned, std::max(1L, std::lround(0.78 * 3)));
  EXPECT_GE(static_cast<int>(layout.room.objects.size()), 4);
  for (size_t i = 3; i < layout.room.objects.size(); ++i) {
    EXPECT_FALSE(layout.room.objects[i].annotated);
  }
}

TEST_F(TwinWorldTest, DeviationMovesOnlyTheScannedObjectsAndIsOffByDefault) {
  EXPECT_FALSE(options_.deviation.Enabled());
  // The calibrated defaults bend surfaces and swap some models, but never move a placement.
  EXPECT_TRUE(TwinDeviationOptions().Enabled());
  EXPECT_FALSE(TwinDeviationOptions().MovesPlacement());
  TwinWorldOptions deviated = options_;
  deviated.deviation.translation_sigma_m = 0.05;
  deviated.deviation.yaw_sigma_deg = 5;
  deviated.deviation.scale_sigma = 0.05;
  const TwinLayout plain = BuildTwinLayout(S2cFile("scene0001_00"), index_, options_, 5);
  const TwinLayout moved = BuildTwinLayout(S2cFile("scene0001_00"), index_, deviated, 5);
  // The room, its openings and the rest of the draws do not depend on the deviation.
  EXPECT_TRUE(plain.raw_from_room.isApprox(moved.raw_from_room));
  EXPECT_EQ(plain.room.has_ceiling, moved.room.has_ceiling);
  for (int m = 0; m < 3; ++m) {
    const Eigen::Matrix4d& a = plain.room.objects[m].room_from_cad;
    const Eigen::Matrix4d& b = moved.room.objects[m].room_from_cad;
    EXPECT_GT((a - b).cwiseAbs().maxCoeff(), 1e-4) << "model " << m;
    // Still standing on the floor: the bottom centre of its box keeps its height.
    const CadModel& model = plain.models[m];
    const Eigen::Vector3d bottom =
        model.bbox_center.cast<double>() - Eigen::Vector3d(0, model.bbox_half_extent.y(), 0);
    EXPECT_NEAR((a * bottom.homogeneous()).z(), (b * bottom.homogeneous()).z(), 1e-9);
    EXPECT_LT(((a - b) * bottom.homogeneous()).head<2>().norm(), 0.3);
  }
  // The annotation is the real file whatever the deviation.
  EXPECT_EQ(moved.real.aligned_models.size(), 3u);
}

TEST_F(TwinWorldTest, AggregationFollowsTheS2cRuleAndMasksLeak) {
  const uint64_t seed = 7;
  const TwinScene scene = SimulateTwinScene(
      BuildTwinLayout(S2cFile("scene0001_00"), index_, options_, seed), options_, seed);
  ASSERT_GT(scene.scan.mesh.NumVertices(), 1000u);
  const ScanInstances instances = BuildInstances(scene.aggregation, scene.segmentation, "twin");
  EXPECT_TRUE(instances.unknown_segments.empty());
  for (int m = 0; m < 3; ++m) {
    const int id = scene.layout.real.aligned_models[m].scannet_instance_id;
    if (id < 0) continue;
    const ScanInstance* instance = instances.FindByNostuffIndex(id);
    ASSERT_NE(instance, nullptr) << "model " << m;
    EXPECT_EQ(instance->seg_group_index, scene.model_group[m]);
    // The group is the model's: most of its vertices lie on that model's surface.
    ASSERT_FALSE(instance->vertices.empty()) << "model " << m;
    int own = 0;
    for (int v : instance->vertices)
      own += scene.scan.vertex_instance[v] == scene.model_instance[m];
    EXPECT_GT(own, 0.5 * instance->vertices.size()) << "model " << m;
  }
  // Segments ignore object borders: some segment holds vertices of two ground-truth instances
  // (the chair touches the table, every model the floor), so some mask leaks.
  std::map<int, std::set<int>> instances_of_segment;
  for (size_t v = 0; v < scene.scan.seg_indices.size(); ++v) {
    if (scene.scan.vertex_instance[v] >= 0) {
      instances_of_segment[scene.scan.seg_indices[v]].insert(scene.scan.vertex_instance[v]);
    }
  }
  int crossing = 0;
  for (const auto& [segment, set] : instances_of_segment) crossing += set.size() > 1;
  EXPECT_GT(crossing, 0);
  // Walls and floor are grouped under ScanNet's labels.
  std::set<std::string> labels;
  for (const SegGroup& g : scene.aggregation.seg_groups) labels.insert(g.label);
  EXPECT_TRUE(labels.count("wall"));
  EXPECT_TRUE(labels.count("floor"));
}

std::map<std::string, std::string> FilesBelow(const std::string& root) {
  std::map<std::string, std::string> files;
  for (const std::string& sub :
       {std::string("scans/scene0001_00"), std::string("scans/scene0002_00"),
        std::string("s2c_completion/per_scene"), std::string("twin_records"),
        std::string("scan2cad"), std::string(".")}) {
    const std::string dir = JoinPaths(root, sub);
    if (!DirectoryExists(dir)) continue;
    for (const std::string& path : ListFiles(dir)) {
      if (Basename(path) == "world.json" && sub != ".") continue;
      files[sub + "/" + Basename(path)] = ReadFileToString(path);
    }
  }
  return files;
}

TEST_F(TwinWorldTest, SameBytesWhateverTheShardingAndResumes) {
  TwinWorldOptions whole = options_;
  whole.out_dir = dir_.File("whole");
  const TwinWorldReport report = GenerateTwinWorld(whole);
  ASSERT_EQ(report.scans.size(), 2u);
  EXPECT_TRUE(report.finalized);
  EXPECT_EQ(report.finalized_scans, 2);
  TwinWorldOptions sharded = options_;
  sharded.out_dir = dir_.File("sharded");
  sharded.shard = ParseShard("1/2");
  EXPECT_FALSE(GenerateTwinWorld(sharded).finalized);
  sharded.shard = ParseShard("0/2");
  EXPECT_TRUE(GenerateTwinWorld(sharded).finalized);
  const auto a = FilesBelow(whole.out_dir), b = FilesBelow(sharded.out_dir);
  EXPECT_GE(a.size(), 12u);
  EXPECT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs between the sharded and whole runs";
  }
  // The annotation is the real file, byte for byte.
  EXPECT_EQ(a.at("s2c_completion/per_scene/s2c_v2_completion_scene0001_00.json"),
            ReadFileToString(S2cFile("scene0001_00")));
  // --resume keeps both scans.
  whole.resume = true;
  const TwinWorldReport again = GenerateTwinWorld(whole);
  ASSERT_EQ(again.scans.size(), 2u);
  EXPECT_TRUE(again.scans[0].kept && again.scans[1].kept);
}

TEST_F(TwinWorldTest, SkipsDegenerateLayoutsWithACountedReason) {
  WriteTestFile(S2cFile("scene0003_00"), "{ not json");
  ScanAnnotation empty;
  empty.id_scan = "scene0004_00";
  empty.world_from_scan = WorldFromScan();
  WriteS2cScene(S2cFile("scene0004_00"), empty);
  ScanAnnotation missing = ReadS2cScene(S2cFile("scene0002_00"));
  missing.id_scan = "scene0005_00";
  missing.aligned_models[0].id_cad = "00000000000000000000000000000000";
  WriteS2cScene(S2cFile("scene0005_00"), missing);
  // A model scaled to 0.1 mm; and a non-finite number, which the reader itself refuses.
  ScanAnnotation flat = ReadS2cScene(S2cFile("scene0002_00"));
  flat.id_scan = "scene0006_00";
  flat.aligned_models[1].world_from_cad.scale = Eigen::Vector3d::Constant(1e-4);
  WriteS2cScene(S2cFile("scene0006_00"), flat);
  std::string text = ReadFileToString(S2cFile("scene0002_00"));
  const size_t at = text.find("\"translation\"");
  ASSERT_NE(at, std::string::npos);
  const size_t open = text.find('[', at);
  text = text.substr(0, open + 1) + "1e999, " + text.substr(text.find(',', open) + 1);
  WriteTestFile(S2cFile("scene0007_00"), text);
  TwinWorldOptions dry = options_;
  dry.dry_run = true;
  dry.out_dir = dir_.File("dry");
  const TwinWorldReport report = GenerateTwinWorld(dry);
  ASSERT_EQ(report.scans.size(), 7u);
  const std::map<std::string, int> expected = {{"unreadable S2C file", 2},
                                               {"no models", 1},
                                               {"missing library model", 1},
                                               {"degenerate scale", 1}};
  EXPECT_EQ(report.skip_counts, expected);
  EXPECT_TRUE(FileExists(dir_.File("dry/twin_dry_run.json")));
  EXPECT_FALSE(DirectoryExists(dir_.File("dry/scans")));
  // A real run skips the same ones and still finalises the two good scans.
  TwinWorldOptions real = options_;
  real.out_dir = dir_.File("real");
  real.scans = {"scene0002_00", "scene0004_00"};
  const TwinWorldReport built = GenerateTwinWorld(real);
  EXPECT_EQ(built.skip_counts, (std::map<std::string, int>{{"no models", 1}}));
  EXPECT_TRUE(built.finalized);
  EXPECT_EQ(built.finalized_scans, 1);
}

TEST_F(TwinWorldTest, JobWritesAPictureOfEachBuiltScan) {
  TwinJobOptions job;
  job.world = options_;
  job.world.out_dir = dir_.File("job");
  job.world.scans = {"scene0002_00"};
  job.pictures = 3;
  const TwinJobReport report = RunTwinJob(job);
  ASSERT_EQ(report.pictures.size(), 1u);
  EXPECT_EQ(report.pictures[0], dir_.File("job/pictures/scene0002_00_twin.png"));
  EXPECT_GT(FileSize(report.pictures[0]), 10000u);
  job.real_scans = dir_.File("missing");
  EXPECT_THROW(RunTwinJob(job), InputError);
}

// The pool of real CAD models: $CAOA_REAL_POOL or out/real/pool in the checkout
// (docs/real-cad-pool.md builds it).
std::string RealPoolDir() {
  if (const char* env = std::getenv("CAOA_REAL_POOL")) return env;
  return "out/real/pool";
}

TEST(TwinWorldRealTest, LaysOutScene0000WithAll27ModelsAtTheirPoses) {
  CAOA_REQUIRE_REAL_DATA();
  if (!FileExists(CadLibraryIndexPath(RealPoolDir()))) {
    GTEST_SKIP() << "real CAD pool not found (" << RealPoolDir()
                 << "; set $CAOA_REAL_POOL); skipping";
  }
  std::map<std::string, CadLibraryEntry> index;
  for (const CadLibraryEntry& e : ListCadLibrary(RealPoolDir())) index[e.Key()] = e;
  TwinWorldOptions options;
  options.library_dir = RealPoolDir();
  options.s2c_dir = JoinPaths(RealDataDir(), "s2c_completion/per_scene");
  const TwinLayout layout = BuildTwinLayout(
      JoinPaths(options.s2c_dir, "s2c_v2_completion_scene0000_00.json"), index, options, 1);
  ASSERT_EQ(layout.skip_reason, "");
  ASSERT_EQ(layout.num_models, 27);
  const Eigen::Matrix4d raw_from_world = layout.real.world_from_scan.InverseMatrix();
  for (int m = 0; m < 27; ++m) {
    const Eigen::Matrix4d expected =
        raw_from_world * layout.real.aligned_models[m].world_from_cad.Matrix();
    const Eigen::Matrix4d twin = layout.raw_from_room * layout.room.objects[m].room_from_cad;
    EXPECT_LT((twin - expected).cwiseAbs().maxCoeff(), 1e-9) << "model " << m;
  }
  // The room's axes: scene0000_00's axis alignment is a -19.000 degree turn about z (data
  // README), so the room is turned by 19 degrees modulo 90 against the raw frame.
  const Eigen::Vector3d room_x = layout.raw_from_room.topLeftCorner<3, 3>().col(0);
  const double angle = std::atan2(room_x.y(), room_x.x()) * 180 / M_PI;
  EXPECT_NEAR(std::remainder(angle - 19.0, 90.0), 0.0, 2.0) << angle;
  // The real room is 8.4 m x 8.7 m; its models span most of it.
  const Vector3f extent = layout.room.interior.Extent();
  EXPECT_GT(extent.x(), 5.0);
  EXPECT_LT(extent.x(), 10.0);
  EXPECT_GT(extent.y(), 5.0);
  EXPECT_LT(extent.y(), 10.0);
  // Clutter: at least the 22 instances the real numbering puts before or between its 21 ids
  // (9 .. 42), more than the 0.78 per model measured on the same scan.
  EXPECT_EQ(layout.ids_needed, 43);
  EXPECT_EQ(layout.clutter_planned, 22);
}

}  // namespace
}  // namespace caoa

namespace caoa {
namespace {

// A share of the objects is scanned as a similar model of the same synset, stretched into the
// annotated box; nothing else of the layout moves.
TEST(TwinSimilarModels, ScansASimilarModelInTheAnnotatedBox) {
  Progress::SetEnabled(false);
  const ScopedTempDir dir;
  const CadModel chair = GenerateCadModel("chair", 11);
  const CadModel other_chair = GenerateCadModel("chair", 21);
  const CadModel table = GenerateCadModel("table", 12);
  WriteCadLibrary(dir.File("library"), {chair, other_chair, table});
  CreateDirectories(dir.File("s2c"));
  ScanAnnotation a;
  a.id_scan = "scene0003_00";
  a.world_from_scan = WorldFromScan();
  a.aligned_models = {Place(table, 1.0, 1.0, 0.0, 0.0, {1.2, 0.75, 0.7}, 0),
                      Place(chair, 1.0, 0.3, 0.0, 0.0, {0.5, 0.85, 0.5}, 1)};
  const std::string s2c = dir.File("s2c/s2c_v2_completion_scene0003_00.json");
  WriteS2cScene(s2c, a);
  std::map<std::string, CadLibraryEntry> index;
  for (const CadLibraryEntry& e : ListCadLibrary(dir.File("library"))) index[e.Key()] = e;
  TwinWorldOptions options;
  options.deviation = TwinDeviationOptions::Off();
  options.library_dir = dir.File("library");
  options.s2c_dir = dir.File("s2c");
  options.split = "all";
  options.min_frames = options.max_frames = 16;
  options.scan.frame_stride_px = 4;
  TwinWorldOptions similar = options;
  similar.deviation.similar_model_share = 1.0;
  EXPECT_TRUE(similar.deviation.Enabled());
  EXPECT_FALSE(similar.deviation.MovesPlacement());
  const TwinLayout plain = BuildTwinLayout(s2c, index, options, 3);
  const TwinLayout swapped = BuildTwinLayout(s2c, index, similar, 3);
  EXPECT_EQ(plain.similar_models, 0);
  // The table has no other table; the chair is scanned as the other chair.
  EXPECT_EQ(swapped.similar_models, 1);
  EXPECT_EQ(swapped.scanned_obj_paths[0], "");
  EXPECT_EQ(swapped.scanned_obj_paths[1],
            index.at(other_chair.synset + "_" + other_chair.model_id).obj_path);
  for (int m = 0; m < 2; ++m) {
    EXPECT_TRUE(
        plain.room.objects[m].room_from_cad.isApprox(swapped.room.objects[m].room_from_cad));
  }
  const TwinScene scene = SimulateTwinScene(swapped, similar, 3);
  const CadModel& scanned = scene.layout.models[1];
  const Aabb box = Aabb::FromPoints(scanned.mesh.vertices);
  const Vector3f lo =
      a.aligned_models[1].center.cast<float>() - a.aligned_models[1].bbox.cast<float>();
  const Vector3f hi =
      a.aligned_models[1].center.cast<float>() + a.aligned_models[1].bbox.cast<float>();
  EXPECT_LT((box.min - lo).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((box.max - hi).cwiseAbs().maxCoeff(), 1e-3);
  // Bent surfaces: the same vertices, moved by about surface_sigma_m (metres) per axis.
  TwinWorldOptions bent = options;
  bent.deviation.surface_sigma_m = 0.03;
  const TwinScene straight = SimulateTwinScene(plain, options, 3);
  const TwinScene bent_scene = SimulateTwinScene(plain, bent, 3);
  const TriangleMesh& a_mesh = straight.layout.models[0].mesh;
  const TriangleMesh& b_mesh = bent_scene.layout.models[0].mesh;
  ASSERT_EQ(a_mesh.vertices.size(), b_mesh.vertices.size());
  const Eigen::Matrix3d linear = plain.room.objects[0].room_from_cad.topLeftCorner<3, 3>();
  double sum_squared = 0.0;
  for (size_t v = 0; v < a_mesh.vertices.size(); ++v) {
    sum_squared +=
        (linear * (b_mesh.vertices[v] - a_mesh.vertices[v]).cast<double>()).squaredNorm() / 3.0;
  }
  const double rms_per_axis = std::sqrt(sum_squared / a_mesh.vertices.size());
  EXPECT_GT(rms_per_axis, 0.01);
  EXPECT_LT(rms_per_axis, 0.08);
  TwinWorldOptions bad = options;
  bad.deviation.similar_model_share = 1.5;
  EXPECT_THROW(bad.deviation.Check(), InputError);
  bad = options;
  bad.deviation.surface_sigma_m = -0.1;
  EXPECT_THROW(bad.deviation.Check(), InputError);
}

}  // namespace
}  // namespace caoa
