#include "caoa/io/scannet.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "caoa/io/categories.h"
#include "caoa/io/ply.h"
#include "caoa/io/scan2cad.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

TEST(ScanNet, BuildInstancesNumbersNonStuffGroups) {
  Aggregation aggregation;
  aggregation.seg_groups = {{0, 0, {10}, "wall"}, {1, 1, {11, 12}, "chair"},
                            {2, 2, {13}, "floor"}, {3, 3, {14}, "table"}};
  Segmentation segmentation;
  segmentation.seg_indices = {10, 11, 12, 13, 14, 99};
  const ScanInstances instances = BuildInstances(aggregation, segmentation, "agg.json");
  EXPECT_EQ(instances.vertex_instance, (std::vector<int>{0, 1, 1, 2, 3, -1}));
  EXPECT_EQ(instances.instances[1].nostuff_index, 0);
  EXPECT_EQ(instances.instances[3].nostuff_index, 1);
  EXPECT_EQ(instances.instances[0].nostuff_index, -1);
  EXPECT_EQ(instances.FindByNostuffIndex(1)->label, "table");
  EXPECT_EQ(instances.FindByNostuffIndex(-1), nullptr);
  EXPECT_EQ(instances.instances[1].vertices, (std::vector<int>{1, 2}));
  EXPECT_TRUE(instances.unknown_segments.empty());
}

// An aggregation that lists segments the segmentation lacks (files of different scans or
// versions) is read with those segments dropped and reported, once each and sorted.
TEST(ScanNet, BuildInstancesReportsSegmentIdsTheSegmentationLacks) {
  Aggregation aggregation;
  aggregation.seg_groups = {{0, 0, {10, 77}, "chair"}, {1, 1, {55, 77, 11}, "table"}};
  Segmentation segmentation;
  segmentation.seg_indices = {10, 11, 11};
  const ScanInstances instances = BuildInstances(aggregation, segmentation, "agg.json");
  EXPECT_EQ(instances.unknown_segments, (std::vector<int>{55, 77}));
  EXPECT_EQ(instances.instances[0].vertices, (std::vector<int>{0}));
  EXPECT_EQ(instances.instances[1].vertices, (std::vector<int>{1, 2}));
}

TEST(ScanNet, WriteReadRoundTrip) {
  ScopedTempDir dir;
  Aggregation aggregation;
  aggregation.scene_id = "scene9999_00";
  aggregation.seg_groups = {{0, 0, {1, 2}, "chair"}};
  WriteAggregation(dir.File("a.json"), aggregation);
  const Aggregation back = ReadAggregation(dir.File("a.json"));
  EXPECT_EQ(back.scene_id, "scene9999_00");
  ASSERT_EQ(back.seg_groups.size(), 1u);
  EXPECT_EQ(back.seg_groups[0].segments, (std::vector<int>{1, 2}));
  Segmentation segs{"scene9999_00", {1, 1, 2}};
  WriteSegmentation(dir.File("s.json"), segs);
  EXPECT_EQ(ReadSegmentation(dir.File("s.json")).seg_indices, segs.seg_indices);
  SceneMeta meta;
  meta.axis_alignment = Eigen::Matrix4d::Identity();
  (*meta.axis_alignment)(0, 3) = 2.5;
  WriteSceneMeta(dir.File("m.txt"), meta);
  const SceneMeta meta_back = ReadSceneMeta(dir.File("m.txt"));
  ASSERT_TRUE(meta_back.axis_alignment.has_value());
  EXPECT_DOUBLE_EQ((*meta_back.axis_alignment)(0, 3), 2.5);
  EXPECT_DOUBLE_EQ(meta_back.fx_depth, 571.623718);
}

TEST(ScanNet, MalformedFiles) {
  ScopedTempDir dir;
  WriteTestFile(dir.File("bad.json"), "{\"segGroups\": [ {\"id\": 0, ");
  EXPECT_THROW(ReadAggregation(dir.File("bad.json")), InputError);
  WriteTestFile(dir.File("nogroups.json"), "{\"sceneId\": \"x\"}");
  EXPECT_THROW(ReadAggregation(dir.File("nogroups.json")), InputError);
  WriteTestFile(dir.File("types.json"), "{\"segIndices\": [1, \"two\"]}");
  EXPECT_THROW(ReadSegmentation(dir.File("types.json")), InputError);
  WriteTestFile(dir.File("meta.txt"), "axisAlignment = 1 0 0\n");
  EXPECT_THROW(ReadSceneMeta(dir.File("meta.txt")), InputError);
  WriteTestFile(dir.File("meta2.txt"), "fx_depth = fast\n");
  EXPECT_THROW(ReadSceneMeta(dir.File("meta2.txt")), InputError);
}

TEST(ScanNet, SegmentationVertexCountMustMatchMesh) {
  ScopedTempDir dir;
  const std::string scene = dir.File("scene0001_00");
  CreateDirectories(scene);
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}};
  const ScanNetPaths paths = ScanNetPaths::ForScene(scene, "scene0001_00");
  WritePlyMesh(paths.mesh, mesh);
  WriteSegmentation(paths.segs, {"scene0001_00", {0, 0}});
  WriteAggregation(paths.aggregation, {"scene0001_00", "x", {{0, 0, {0}, "chair"}}});
  try {
    ReadScanNetScene(scene);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), paths.segs);
    EXPECT_NE(error.reason().find("3 vertices"), std::string::npos);
  }
}

// A ScanNet test scan has a segmentation and no aggregation: it is read with its segments and
// no instances; an aggregation without its segmentation is still refused, naming the missing file.
TEST(ScanNet, SegmentationWithoutAggregationIsATestScan) {
  ScopedTempDir dir;
  const std::string scene = dir.File("scene0707_00");
  CreateDirectories(scene);
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}};
  const ScanNetPaths paths = ScanNetPaths::ForScene(scene, "scene0707_00");
  WritePlyMesh(paths.mesh, mesh);
  WriteSegmentation(paths.segs, {"scene0707_00", {4, 4, 5}});
  const ScanNetScene test_scan = ReadScanNetScene(scene);
  EXPECT_EQ(test_scan.segmentation.seg_indices, (std::vector<int>{4, 4, 5}));
  EXPECT_TRUE(test_scan.aggregation.seg_groups.empty());
  EXPECT_TRUE(test_scan.instances.instances.empty());

  std::remove(paths.segs.c_str());
  WriteAggregation(paths.aggregation, {"scene0707_00", "x", {{0, 0, {4}, "chair"}}});
  try {
    ReadScanNetScene(scene);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), paths.segs);
    EXPECT_NE(error.reason().find(paths.aggregation), std::string::npos) << error.what();
  }
}

TEST(ScanNet, RealScene) {
  CAOA_REQUIRE_REAL_DATA();
  const ScanNetScene scene = ReadScanNetScene(RealDataDir() + "/scannet/scene0000_00");
  EXPECT_EQ(scene.scene_id, "scene0000_00");
  EXPECT_EQ(scene.mesh.NumVertices(), 81369u);
  EXPECT_EQ(scene.segmentation.seg_indices.size(), 81369u);
  EXPECT_EQ(scene.aggregation.seg_groups.size(), 55u);
  EXPECT_TRUE(scene.instances.unknown_segments.empty());  // Its two files agree.
  EXPECT_FALSE(scene.meta.axis_alignment.has_value());  // This scan has none.
  EXPECT_EQ(scene.meta.depth_width, 640);
  EXPECT_EQ(scene.meta.depth_height, 480);
  EXPECT_NEAR(scene.meta.fx_depth, 571.623718, 1e-6);
  EXPECT_EQ(scene.meta.scene_type, "Bedroom / Hotel");
  int non_stuff = 0, labelled_vertices = 0;
  for (const ScanInstance& instance : scene.instances.instances) {
    if (instance.nostuff_index >= 0) ++non_stuff;
    EXPECT_FALSE(instance.vertices.empty()) << instance.label;
    labelled_vertices += instance.vertices.size();
  }
  EXPECT_EQ(non_stuff, 55 - 10);  // One floor and nine wall groups.
  EXPECT_GT(labelled_vertices, 60000);
}

// Every annotated model of scene0000_00 with scannet_instance_id >= 0 must resolve to a ScanNet
// instance whose label agrees with its CAD category, and lie where the annotation puts it.
TEST(ScanNet, RealS2cInstanceIdsResolveToMatchingLabels) {
  CAOA_REQUIRE_REAL_DATA();
  const ScanNetScene scene = ReadScanNetScene(RealDataDir() + "/scannet/scene0000_00");
  const ScanAnnotation annotation = ReadS2cScene(
      RealDataDir() + "/s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json");
  ASSERT_EQ(annotation.aligned_models.size(), 27u);
  const Eigen::Matrix4d scan_from_world = annotation.world_from_scan.Matrix().inverse();
  int resolved = 0, agree = 0, near = 0;
  for (const AlignedModel& model : annotation.aligned_models) {
    if (model.scannet_instance_id < 0) continue;
    const ScanInstance* instance = scene.instances.FindByNostuffIndex(model.scannet_instance_id);
    ASSERT_NE(instance, nullptr) << model.scannet_instance_id;
    ++resolved;
    const bool label_ok = LabelAgreesWithSynset(instance->label, model.catid_cad);
    agree += label_ok;
    // Annotated box centre in the scan frame vs the instance's points.
    const Eigen::Vector4d center = scan_from_world * model.world_from_cad.Matrix() *
                                   model.center.homogeneous();
    Points points;
    for (int v : instance->vertices) points.push_back(scene.mesh.vertices[v]);
    const Aabb box = Aabb::FromPoints(points);
    const double distance = (box.Center().cast<double>() - center.head<3>()).norm();
    near += distance < 0.3;
    if (!label_ok || distance >= 0.3) {
      std::printf("  model %s_%s id %d -> '%s' (label %s, box centre %.2f m away)\n",
                  model.catid_cad.c_str(), model.id_cad.c_str(), model.scannet_instance_id,
                  instance->label.c_str(), label_ok ? "agrees" : "DISAGREES", distance);
    }
  }
  EXPECT_EQ(resolved, 21);  // 27 annotated models, 6 without an instance.
  EXPECT_GE(agree, resolved - 1);  // All but at most one (printed above).
  EXPECT_GE(near, resolved - 2);
}

}  // namespace
}  // namespace caoa
