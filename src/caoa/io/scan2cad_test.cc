#include "caoa/io/scan2cad.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "caoa/io/categories.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

ScanAnnotation ExampleScan() {
  ScanAnnotation scan;
  scan.id_scan = "scene0001_00";
  scan.world_from_scan = Pose9::FromWxyz(Eigen::Vector3d(1, 2, 3), {M_SQRT1_2, -M_SQRT1_2, 0, 0},
                                         Eigen::Vector3d::Ones());
  AlignedModel chair;
  chair.catid_cad = "03001627";
  chair.id_cad = "0123456789abcdef0123456789abcdef";
  chair.world_from_cad = Pose9::FromWxyz(Eigen::Vector3d(0.5, 0, 1), {1, 0, 0, 0},
                                         Eigen::Vector3d(0.5, 0.8, 0.6));
  chair.bbox = Eigen::Vector3d(0.3, 0.4, 0.3);
  chair.center = Eigen::Vector3d(0, 0.05, -0.01);
  chair.sym = Symmetry::kNone;
  chair.scannet_instance_id = 4;
  chair.keypoints_cad = {1, 2, 3};
  AlignedModel table = chair;
  table.catid_cad = "04379243";
  table.sym = Symmetry::kRotate4;
  table.scannet_instance_id = -1;
  scan.aligned_models = {chair, table, chair};
  return scan;
}

TEST(Scan2Cad, FullAnnotationsRoundTrip) {
  ScopedTempDir dir;
  WriteFullAnnotations(dir.File("full.json"), {ExampleScan()});
  const auto scans = ReadFullAnnotations(dir.File("full.json"));
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].id_scan, "scene0001_00");
  ASSERT_EQ(scans[0].aligned_models.size(), 3u);
  EXPECT_EQ(scans[0].aligned_models[1].sym, Symmetry::kRotate4);
  EXPECT_TRUE(scans[0].aligned_models[0].world_from_cad.scale.isApprox(Eigen::Vector3d(0.5, 0.8, 0.6)));
  EXPECT_EQ(scans[0].aligned_models[0].keypoints_cad, (std::vector<double>{1, 2, 3}));
  // full_annotations.json has no scannet_instance_id.
  EXPECT_EQ(scans[0].aligned_models[0].scannet_instance_id, -1);
}

TEST(Scan2Cad, S2cSceneKeepsInstanceIds) {
  ScopedTempDir dir;
  WriteS2cScene(dir.File("s.json"), ExampleScan());
  const ScanAnnotation scan = ReadS2cScene(dir.File("s.json"));
  EXPECT_EQ(scan.aligned_models[0].scannet_instance_id, 4);
  EXPECT_EQ(scan.aligned_models[1].scannet_instance_id, -1);
}

TEST(Scan2Cad, AppearancesRoundTripAndDerivation) {
  ScopedTempDir dir;
  const CadAppearances derived = AppearancesFromAnnotations({ExampleScan()});
  const std::string chair_key = "03001627_0123456789abcdef0123456789abcdef";
  EXPECT_EQ(derived.at("scene0001_00").at(chair_key), 2);
  WriteCadAppearances(dir.File("app.json"), derived);
  EXPECT_EQ(ReadCadAppearances(dir.File("app.json")), derived);
}

TEST(Scan2Cad, BenchmarkPoseConvention) {
  const ScanAnnotation scan = ExampleScan();
  const AlignedModel& model = scan.aligned_models[0];
  const Pose9 pose = BenchmarkPoseInScan(scan.world_from_scan, model);
  // The benchmark pose is scan_from_cad * T(-center): pose(p) = scan_from_cad(p - center).
  const Eigen::Matrix4d scan_from_cad =
      scan.world_from_scan.Matrix().inverse() * model.world_from_cad.Matrix();
  const Eigen::Vector3d p(0.1, 0.2, 0.3);
  const Eigen::Vector4d expected = scan_from_cad * (p - model.center).homogeneous();
  EXPECT_TRUE(pose.Apply(p).isApprox(expected.head<3>(), 1e-12));
  const Pose9 same = BenchmarkPoseFromScanFromCad(scan_from_cad, model.center);
  EXPECT_TRUE(same.Matrix().isApprox(pose.Matrix(), 1e-12));
}

TEST(Scan2Cad, MalformedFiles) {
  ScopedTempDir dir;
  WriteTestFile(dir.File("a.json"), "[{\"id_scan\": \"x\", \"trs\": {}}]");
  EXPECT_THROW(ReadFullAnnotations(dir.File("a.json")), InputError);
  WriteTestFile(dir.File("b.json"), "not json");
  EXPECT_THROW(ReadFullAnnotations(dir.File("b.json")), InputError);
  WriteTestFile(dir.File("c.json"), "{\"x\": {\"k\": -1}}");
  EXPECT_THROW(ReadCadAppearances(dir.File("c.json")), InputError);
  WriteTestFile(dir.File("e.json"), "");
  EXPECT_THROW(ReadCadAppearances(dir.File("e.json")), InputError);
  // A NaN in a pose is rejected with its location.
  std::string text = ReadFileToString([&] {
    WriteS2cScene(dir.File("ok.json"), ExampleScan());
    return dir.File("ok.json");
  }());
  const size_t pos = text.find("0.8");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 3, "NaN");
  WriteTestFile(dir.File("nan.json"), text);
  try {
    ReadS2cScene(dir.File("nan.json"));
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), dir.File("nan.json"));
  }
}

TEST(Scan2Cad, RealS2cCompletionStatistics) {
  CAOA_REQUIRE_REAL_DATA();
  const std::vector<ScanAnnotation> scans =
      ReadS2cFolder(RealDataDir() + "/s2c_completion/per_scene");
  EXPECT_EQ(scans.size(), 1505u);
  size_t models = 0, with_instance = 0;
  std::vector<size_t> per_scene;
  std::map<BenchmarkClass, int> per_class;
  for (const ScanAnnotation& scan : scans) {
    models += scan.aligned_models.size();
    per_scene.push_back(scan.aligned_models.size());
    for (const AlignedModel& model : scan.aligned_models) {
      with_instance += model.scannet_instance_id >= 0;
      ++per_class[BenchmarkClassOfSynset(model.catid_cad)];
      EXPECT_TRUE(model.world_from_cad.IsFinite());
    }
  }
  // The README's statistics leave one scene out; allow for it.
  EXPECT_GE(models, 14218u);
  EXPECT_LE(models, 14218u + 40);
  EXPECT_GE(with_instance, 11145u);
  std::nth_element(per_scene.begin(), per_scene.begin() + per_scene.size() / 2, per_scene.end());
  EXPECT_EQ(per_scene[per_scene.size() / 2], 8u);
  EXPECT_GE(per_class[BenchmarkClass::kChair], 4672);
  EXPECT_GE(per_class[BenchmarkClass::kTable], 2615);
}

}  // namespace
}  // namespace caoa
