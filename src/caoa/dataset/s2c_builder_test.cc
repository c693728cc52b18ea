#include "caoa/dataset/s2c_builder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <set>

#include "caoa/dataset/storage.h"
#include "caoa/geometry/primitives.h"
#include "caoa/io/cad_library.h"
#include "caoa/sim/world.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"

namespace caoa {
namespace {

// Squared distance from p to triangle (a, b, c) (closest point by region, after Ericson).
double PointTriangleDistanceSq(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                               const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).squaredNorm();
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).squaredNorm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).squaredNorm();
  }
  const double denominator = 1.0 / (va + vb + vc);
  return (p - (a + ab * vb * denominator + ac * vc * denominator)).squaredNorm();
}

double DistanceToMesh(const Vector3f& point, const TriangleMesh& mesh) {
  double best = std::numeric_limits<double>::infinity();
  for (const Vector3i& f : mesh.faces) {
    best =
        std::min(best, PointTriangleDistanceSq(
                           point.cast<double>(), mesh.vertices[f[0]].cast<double>(),
                           mesh.vertices[f[1]].cast<double>(), mesh.vertices[f[2]].cast<double>()));
  }
  return std::sqrt(best);
}

// One simulated world for the whole test binary (two scenes, generated once).
class S2cBuilderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Progress::SetEnabled(false);
    world_ = new ScopedTempDir();
    WorldOptions options = NamedWorld("tiny", world_->path());
    options.num_scenes = 2;
    options.scan.num_frames = 24;
    options.room.fixed_object_count = 12;
    GenerateWorld(options);
  }
  static void TearDownTestSuite() {
    delete world_;
    world_ = nullptr;
  }

  static S2cBuildOptions Options(const std::string& out_dir) {
    S2cBuildOptions options;
    options.scans_dir = world_->File("scans");
    options.annotations = world_->File("s2c_completion/per_scene");
    options.cad_root = world_->File("shapenet");
    options.out_dir = out_dir;
    options.target_points = 2048;  // Small and fast; the default is 16384.
    return options;
  }

  static ScopedTempDir* world_;
};

ScopedTempDir* S2cBuilderTest::world_ = nullptr;

TEST(S2cContext, PointsInTheGrownBoxThatAreNotObjectAreExactlyTheContext) {
  // A lattice of points 0.1 apart; the object is a block in the middle.
  Points scan;
  std::vector<bool> is_object;
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 20; ++j) {
      for (int k = -20; k <= 20; ++k) {
        scan.emplace_back(0.1f * i + 0.013f, 0.1f * j + 0.027f, 0.1f * k + 0.041f);
        is_object.push_back(std::abs(i) <= 3 && std::abs(j) <= 2 && std::abs(k) <= 5);
      }
    }
  }
  Points object;
  for (size_t v = 0; v < scan.size(); ++v) {
    if (is_object[v]) object.push_back(scan[v]);
  }
  const Aabb box = Aabb::FromPoints(object);
  const float radius = 1.0f;
  const std::vector<int> context = ContextIndices(scan, is_object, box, radius);
  const std::set<int> context_set(context.begin(), context.end());
  // Dim_ctxt = Dim_obj + R_ctxt on every dimension: R / 2 beyond each face.
  int expected = 0;
  for (size_t v = 0; v < scan.size(); ++v) {
    const Vector3f& p = scan[v];
    bool inside = true;
    for (int axis = 0; axis < 3; ++axis) {
      inside &= p[axis] >= box.min[axis] - radius / 2 && p[axis] <= box.max[axis] + radius / 2;
    }
    const bool in_context = inside && !is_object[v];
    expected += in_context;
    EXPECT_EQ(context_set.count(static_cast<int>(v)), in_context ? 1u : 0u) << v;
  }
  EXPECT_EQ(static_cast<int>(context.size()), expected);
  EXPECT_GT(expected, 100);
  // The context box is grown on every dimension: its extent is the object's plus R.
  const Aabb context_box = Aabb::FromPoints([&] {
    Points points;
    for (int v : context) points.push_back(scan[v]);
    return points;
  }());
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(context_box.Extent()[axis], box.Extent()[axis] + radius, 0.1f + 1e-4f) << axis;
  }
  // R = 0: only non-object points inside the object's own box (none in a solid block).
  EXPECT_TRUE(ContextIndices(scan, is_object, box, 0.0f).empty());
}

TEST(S2cSplit, RoomsStayInOneSplitInThePapersProportions) {
  std::vector<ScanAnnotation> scans;
  for (int room = 0; room < 300; ++room) {
    for (int scan = 0; scan < 1 + room % 3; ++scan) {
      ScanAnnotation annotation;
      char id[32];
      std::snprintf(id, sizeof(id), "scene%04d_%02d", room, scan);
      annotation.id_scan = id;
      annotation.aligned_models.resize(1 + (room * 7 + scan) % 9);
      for (size_t m = 0; m < annotation.aligned_models.size(); ++m) {
        annotation.aligned_models[m].scannet_instance_id = m % 4 == 3 ? -1 : static_cast<int>(m);
      }
      scans.push_back(annotation);
    }
  }
  const auto split = SplitScansByRoom(scans, kS2cTestFraction, 2024);
  double test_pairs = 0, all_pairs = 0;
  std::map<std::string, std::set<std::string>> splits_of_room;
  for (const ScanAnnotation& scan : scans) {
    const std::string& s = split.at(scan.id_scan);
    ASSERT_TRUE(s == "train" || s == "test");
    splits_of_room[RoomOfScan(scan.id_scan)].insert(s);
    for (const AlignedModel& model : scan.aligned_models) {
      all_pairs += model.scannet_instance_id >= 0;
      test_pairs += (model.scannet_instance_id >= 0) * (s == "test");
    }
  }
  EXPECT_EQ(splits_of_room.size(), 300u);
  for (const auto& [room, sets] : splits_of_room) EXPECT_EQ(sets.size(), 1u) << room;
  EXPECT_NEAR(test_pairs / all_pairs, kS2cTestFraction, 0.005);
  EXPECT_EQ(SplitScansByRoom(scans, kS2cTestFraction, 2024), split);
  EXPECT_NE(SplitScansByRoom(scans, kS2cTestFraction, 7), split);
  EXPECT_EQ(RoomOfScan("scene0012_02"), "scene0012");
  EXPECT_EQ(RoomOfScan("custom"), "custom");
}

TEST(S2cSample, SkipsNothingSilentlyAndRefusesTinyInstances) {
  ScanNetScene scene;
  scene.mesh.vertices = {Vector3f(0, 0, 0), Vector3f(1, 0, 0)};
  ScanInstance tiny;
  tiny.nostuff_index = 0;
  tiny.vertices = {0, 1};
  scene.instances.instances.push_back(tiny);
  scene.instances.vertex_instance = {0, 0};
  ScanAnnotation annotation;
  annotation.id_scan = "scene_tiny";
  annotation.aligned_models.resize(1);
  const TriangleMesh box = MakeBox(Vector3f::Constant(-0.5f), Vector3f::Constant(0.5f));
  EXPECT_THROW(MakeS2cSample(scene, annotation, 0, 0, box, "train", S2cBuildOptions{}), Error);
}

TEST_F(S2cBuilderTest, SamplesHoldInstanceContextAndTargetOnThePosedCad) {
  ScopedTempDir out;
  S2cBuildOptions options = Options(out.path());
  options.test_fraction = 0.5;  // With two scenes: one in each split.
  S2cBuildReport report = BuildS2cDataset(options);
  std::printf("%s", report.Summary().c_str());
  ASSERT_GT(report.pairs, 5);
  EXPECT_EQ(report.scenes, 2);
  EXPECT_GT(report.skipped["no_instance"], 0);  // The world leaves ~22% without instance.
  int skipped = 0;
  for (const auto& [reason, count] : report.skipped) skipped += count;
  EXPECT_EQ(report.pairs + skipped, report.models);
  EXPECT_EQ(report.pairs_per_split.at("train") + report.pairs_per_split.at("test"), report.pairs);

  const DatasetReader reader = DatasetReader::Open(out.path(), "s2c");
  ASSERT_EQ(static_cast<int>(reader.size()), report.pairs);
  std::map<std::string, std::set<std::string>> splits_of_scene;
  std::map<std::string, CadLibraryEntry> library;
  for (const CadLibraryEntry& entry : ListCadLibrary(options.cad_root))
    library[entry.Key()] = entry;
  for (size_t i = 0; i < reader.size(); ++i) {
    const CompletionSample sample = reader.Read(i);
    splits_of_scene[sample.scene_id].insert(sample.split);
    const ScanAnnotation annotation = ReadS2cScene(
        JoinPaths(options.annotations, "s2c_v2_completion_" + sample.scene_id + ".json"));
    const int model_index = std::stoi(sample.sample_id.substr(sample.sample_id.find('/') + 1));
    const AlignedModel& model = annotation.aligned_models.at(model_index);
    EXPECT_EQ(sample.scannet_instance_id, model.scannet_instance_id);
    EXPECT_EQ(sample.catid_cad, model.catid_cad);
    EXPECT_EQ(sample.symmetry, model.sym);
    EXPECT_EQ(sample.target.size(), 2048u);
    EXPECT_GE(sample.object.size(), 3u);
    if (i % 3 != 0) continue;  // The geometric checks below on every third sample (speed).
    // Object = the instance's vertices; context = grown box minus object.
    const ScanNetScene scene = ReadScanNetScene(JoinPaths(options.scans_dir, sample.scene_id));
    const ScanInstance* instance = scene.instances.FindByNostuffIndex(model.scannet_instance_id);
    ASSERT_NE(instance, nullptr);
    ASSERT_EQ(sample.object.size(), instance->vertices.size());
    for (size_t k = 0; k < sample.object.size(); ++k) {
      EXPECT_EQ(sample.object[k], scene.mesh.vertices[instance->vertices[k]]);
    }
    const Aabb context_box = Aabb::FromPoints(sample.object).GrownBy(options.context_radius_m);
    for (const Vector3f& p : sample.context) ASSERT_TRUE(context_box.Contains(p));
    EXPECT_EQ(sample.context.size() + sample.object.size(),
              static_cast<size_t>(
                  std::count_if(scene.mesh.vertices.begin(), scene.mesh.vertices.end(),
                                [&](const Vector3f& p) { return context_box.Contains(p); })));
    // Target: on the CAD surface posed by inverse(world_from_scan) * world_from_cad.
    TriangleMesh posed = LoadCadModel(library.at(model.Key())).mesh;
    TransformMesh(annotation.world_from_scan.InverseMatrix() * model.world_from_cad.Matrix(),
                  &posed);
    for (size_t k = 0; k < sample.target.size(); k += 97) {
      EXPECT_LT(DistanceToMesh(sample.target[k], posed), 1e-4) << sample.sample_id;
    }
    EXPECT_TRUE(sample.scan_from_cad.Matrix().isApprox(
        annotation.world_from_scan.InverseMatrix() * model.world_from_cad.Matrix(), 1e-9));
    // The scan saw the object: its points lie near the target surface.
    double near = 0;
    for (const Vector3f& p : sample.object) near += DistanceToMesh(p, posed) < 0.05;
    EXPECT_GT(near / sample.object.size(), 0.8) << sample.sample_id;
  }
  // Splits by scene: no scene in both.
  EXPECT_EQ(splits_of_scene.size(), 2u);
  std::set<std::string> splits_seen;
  for (const auto& [scene, splits] : splits_of_scene) {
    EXPECT_EQ(splits.size(), 1u) << scene;
    splits_seen.insert(*splits.begin());
  }
  EXPECT_EQ(splits_seen.size(), 2u);
}

TEST_F(S2cBuilderTest, SameSeedSameBytesWhateverTheSharding) {
  ScopedTempDir whole, again, sharded;
  BuildS2cDataset(Options(whole.path()));
  BuildS2cDataset(Options(again.path()));
  const std::string name = "s2c.0-of-1.caoads";
  EXPECT_EQ(ReadFileToString(whole.File(name)), ReadFileToString(again.File(name)));
  for (int shard = 0; shard < 2; ++shard) {
    S2cBuildOptions options = Options(sharded.path());
    options.shard = {shard, 2};
    S2cBuildReport report = BuildS2cDataset(options);
    EXPECT_EQ(report.scenes, 1);
  }
  const DatasetReader a = DatasetReader::Open(whole.path(), "s2c");
  const DatasetReader b = DatasetReader::Open(sharded.path(), "s2c");
  ASSERT_EQ(a.size(), b.size());
  std::map<std::string, size_t> index_in_b;
  for (size_t i = 0; i < b.size(); ++i) index_in_b[b.entry(i).sample_id] = i;
  for (size_t i = 0; i < a.size(); ++i) {
    const CompletionSample x = a.Read(i);
    const CompletionSample y = b.Read(index_in_b.at(x.sample_id));
    EXPECT_EQ(x.target, y.target) << x.sample_id;
    EXPECT_EQ(x.context, y.context) << x.sample_id;
    EXPECT_EQ(x.split, y.split) << x.sample_id;
  }
}

TEST_F(S2cBuilderTest, ResumeKeepsACompleteShardWithTheSameOptions) {
  ScopedTempDir out;
  const S2cBuildReport first = BuildS2cDataset(Options(out.path()));
  const std::string binary = first.binary_path;
  const auto written = std::filesystem::last_write_time(binary);
  S2cBuildOptions options = Options(out.path());
  options.resume = true;
  const S2cBuildReport kept = BuildS2cDataset(options);
  EXPECT_TRUE(kept.resumed);
  EXPECT_EQ(kept.pairs, first.pairs);
  EXPECT_EQ(kept.skipped, first.skipped);
  EXPECT_EQ(std::filesystem::last_write_time(binary), written);
  // Other options: rebuilt.
  options.context_radius_m = 0.5f;
  const S2cBuildReport rebuilt = BuildS2cDataset(options);
  EXPECT_FALSE(rebuilt.resumed);
  // A truncated shard is rebuilt too.
  const std::string bytes = ReadFileToString(binary);
  WriteTestFile(binary, bytes.substr(0, bytes.size() / 2));
  EXPECT_FALSE(BuildS2cDataset(options).resumed);
  EXPECT_EQ(DatasetReader::Open(out.path(), "s2c").size(), static_cast<size_t>(first.pairs));
}

TEST_F(S2cBuilderTest, AssociationModeRecoversTheTrueIds) {
  ScopedTempDir out;
  S2cBuildOptions options = Options(out.path());
  options.use_truth_ids = false;
  options.target_points = 256;
  S2cBuildReport report = BuildS2cDataset(options);
  std::printf("[ builder  ] association mode: %s", report.Summary().c_str());
  ASSERT_GT(report.association.models, 10);
  EXPECT_GE(report.association.Precision(), 0.9);
  EXPECT_GE(report.association.Recall(), 0.9);
  const DatasetReader reader = DatasetReader::Open(out.path(), "s2c");
  EXPECT_EQ(static_cast<int>(reader.size()), report.pairs);
}

TEST_F(S2cBuilderTest, BadModelsAndScenesAreSkippedWithAReason) {
  ScopedTempDir out, annotations;
  const std::string source = world_->File("s2c_completion/per_scene");
  const std::vector<std::string> files = ListFiles(source, ".json");
  ASSERT_EQ(files.size(), 2u);
  ScanAnnotation first = ReadS2cScene(files[0]);
  ASSERT_GE(first.aligned_models.size(), 3u);
  int with_instance = 0;
  for (const AlignedModel& model : first.aligned_models)
    with_instance += model.scannet_instance_id >= 0;
  ASSERT_GE(with_instance, 3);
  // One model with an unknown CAD, one naming an instance the scan does not have, one flat (a
  // scale component ~1e-12, as 74 real models have).
  int changed = 0, flat_index = -1;
  for (size_t m = 0; m < first.aligned_models.size(); ++m) {
    AlignedModel& model = first.aligned_models[m];
    if (model.scannet_instance_id < 0) continue;
    if (changed == 0) model.id_cad = "00000000000000000000000000000000";
    if (changed == 1) model.scannet_instance_id = 999;
    if (changed == 2) {
      model.world_from_cad.scale.y() *= 1e-12;
      flat_index = static_cast<int>(m);
    }
    if (++changed == 3) break;
  }
  WriteS2cScene(annotations.File(Basename(files[0])), first);
  // A scan whose folder is missing.
  ScanAnnotation ghost = ReadS2cScene(files[1]);
  ghost.id_scan = "scene9999_00";
  WriteS2cScene(annotations.File("s2c_v2_completion_scene9999_00.json"), ghost);

  S2cBuildOptions options = Options(out.path());
  options.annotations = annotations.path();
  S2cBuildReport report = BuildS2cDataset(options);
  EXPECT_EQ(report.skipped["cad_missing"], 1);
  EXPECT_EQ(report.skipped["instance_not_found"], 1);
  EXPECT_EQ(report.skipped["scene_missing"], static_cast<int>(ghost.aligned_models.size()));
  EXPECT_EQ(report.skipped["flat_scale"], 1);
  ASSERT_EQ(report.flat_models.size(), 1u);
  EXPECT_EQ(report.flat_models[0], first.id_scan + " model " + std::to_string(flat_index) + " (" +
                                       first.aligned_models[flat_index].Key() + ")");
  EXPECT_EQ(report.missing_scenes, std::vector<std::string>{"scene9999_00"});
  const std::string unknown_cad = first.aligned_models[0].catid_cad + "_" + std::string(32, '0');
  EXPECT_EQ(report.missing_cads.count(unknown_cad), 1u);
  EXPECT_EQ(report.scenes, 2);
  EXPECT_GT(report.pairs, 0);
  EXPECT_EQ(report.Summary().find("empty dataset"), std::string::npos);
  // The lists survive --resume (read back from the manifest).
  options.resume = true;
  const S2cBuildReport kept = BuildS2cDataset(options);
  EXPECT_TRUE(kept.resumed);
  EXPECT_EQ(kept.flat_models, report.flat_models);
  EXPECT_EQ(kept.missing_scenes, report.missing_scenes);
  EXPECT_EQ(kept.missing_cads, report.missing_cads);
  options.resume = false;
  // Every instance "too small": all skipped, counted, no crash, an empty but valid shard.
  options.min_object_points = 1000000;
  S2cBuildReport none = BuildS2cDataset(options);
  EXPECT_EQ(none.pairs, 0);
  EXPECT_EQ(none.skipped["too_few_points"], with_instance - 3);
  EXPECT_EQ(DatasetReader::Open(out.path(), "s2c").size(), 0u);
  EXPECT_NE(none.Summary().find("warning: empty dataset"), std::string::npos) << none.Summary();
  // Bad options.
  options.scans_dir = out.File("nowhere");
  EXPECT_THROW(BuildS2cDataset(options), InputError);
}

// The real scene0000_00: every expert id resolves to an instance (the nostuff convention); the
// six real ShapeNet models in the fixture are not among the scene's, so no pair is written.
TEST(S2cBuilderReal, Scene0000IdsResolveAndMissingCadIsCounted) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string real = RealDataDir();
  ScopedTempDir annotations, out;
  const std::string file = "s2c_v2_completion_scene0000_00.json";
  WriteTestFile(annotations.File(file),
                ReadFileToString(JoinPaths(real, "s2c_completion/per_scene/" + file)));
  S2cBuildOptions options;
  options.scans_dir = JoinPaths(real, "scannet");
  options.annotations = annotations.path();
  options.cad_root = JoinPaths(real, "shapenet");
  options.out_dir = out.path();
  S2cBuildReport report = BuildS2cDataset(options);
  EXPECT_EQ(report.models, 27);
  EXPECT_EQ(report.skipped["no_instance"], 6);
  EXPECT_EQ(report.skipped["cad_missing"], 21);
  EXPECT_EQ(report.skipped.count("instance_not_found"), 0u);
  EXPECT_EQ(report.pairs, 0);
}

// Every one of the 1,505 real S2C-Completion files through the builder: the scans other than
// scene0000_00 have no folder and the six real ShapeNet models are not the scene's, so no pair is
// written, but every model is counted under one reason, the 74 flat models (58 scans) are skipped
// by name whatever else is missing, and the missing scans and CAD models are listed once.
TEST(S2cBuilderReal, AllRealAnnotationFilesSkipFlatModelsByName) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string real = RealDataDir();
  ScopedTempDir out;
  Progress::SetEnabled(false);
  S2cBuildOptions options;
  options.scans_dir = JoinPaths(real, "scannet");
  options.annotations = JoinPaths(real, "s2c_completion/per_scene");
  options.cad_root = JoinPaths(real, "shapenet");
  options.out_dir = out.path();
  options.target_points = 256;
  const S2cBuildReport report = BuildS2cDataset(options);
  EXPECT_EQ(report.scenes, 1505);
  EXPECT_EQ(report.models, 14218);
  int counted = 0;
  for (const auto& [reason, count] : report.skipped) counted += count;
  EXPECT_EQ(counted + report.pairs, report.models);
  EXPECT_EQ(report.skipped.at("flat_scale"), 74);
  ASSERT_EQ(report.flat_models.size(), 74u);
  EXPECT_EQ(report.flat_models.front(),
            "scene0006_01 model 3 (03211117_28b6e44e37586fd797e8123bbbc761d8)");
  std::set<std::string> flat_scans;
  for (const std::string& name : report.flat_models) flat_scans.insert(name.substr(0, 12));
  EXPECT_EQ(flat_scans.size(), 58u);
  EXPECT_EQ(report.missing_scenes.size(), 1504u);
  EXPECT_EQ(std::count(report.missing_scenes.begin(), report.missing_scenes.end(),
                       std::string("scene0000_00")),
            0);
  EXPECT_EQ(report.skipped.at("scene_missing"), 14218 - 27 - 74);
  EXPECT_EQ(report.skipped.at("no_instance"), 6);
  EXPECT_EQ(report.skipped.at("cad_missing"), 21);
  EXPECT_EQ(report.missing_cads.size(), 17u);
  EXPECT_EQ(report.pairs, 0);
  const std::string summary = report.Summary();
  EXPECT_NE(summary.find("warning: empty dataset"), std::string::npos) << summary;
  EXPECT_NE(summary.find("scans without a folder in --scans: 1504 of 1505"), std::string::npos)
      << summary;
  // One line per list, not one per scan.
  EXPECT_LT(std::count(summary.begin(), summary.end(), '\n'), 20) << summary;
}

}  // namespace
}  // namespace caoa
