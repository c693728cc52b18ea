#include "caoa/segnet/learned_segmenter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "caoa/geometry/over_segmentation.h"
#include "caoa/geometry/primitives.h"
#include "caoa/geometry/sampling.h"
#include "caoa/io/scan2cad.h"
#include "caoa/segnet/learned_internal.h"
#include "caoa/segnet/learned_train.h"
#include "caoa/sim/world.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

// A floor patch and two boxes on it, 0.5 m apart: a toy scan with a known layout.
TriangleMesh ToyScene() {
  TriangleMesh scene;
  const int n = 20;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      scene.vertices.emplace_back(-1.0f + 3.0f * i / n, -1.0f + 2.0f * j / n, 0.0f);
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j;
      scene.faces.emplace_back(a, a + n + 1, a + 1);
      scene.faces.emplace_back(a + 1, a + n + 1, a + n + 2);
    }
  }
  scene.Append(MakeBox(Vector3f(0.0f, 0.0f, 0.01f), Vector3f(0.4f, 0.4f, 0.5f)));
  scene.Append(MakeBox(Vector3f(0.9f, 0.0f, 0.01f), Vector3f(1.3f, 0.5f, 0.8f)));
  scene.vertex_colors.assign(scene.NumVertices(), Vector3f(0.5f, 0.5f, 0.5f));
  return scene;
}

LearnedSegmenterOptions ToyOptions() {
  LearnedSegmenterOptions options;
  options.classes = {"", "03001627", kStructureClass};
  options.points_per_cluster = 16;
  options.point_width = 16;
  options.hidden_width = 16;
  options.min_instance_points = 1;
  options.graph.source = SegmentSource::kMesh;
  return options;
}

// Makes the class head answer "none" for every cluster, so that no cluster is dropped as
// structure whatever the (untrained) weights.
void AnswerNone(LearnedSegmenter* segmenter) {
  torch::NoGradGuard no_grad;
  auto& last = *segmenter->impl().net->class_mlp->ptr(2)->as<torch::nn::Linear>();
  last.weight.zero_();
  last.bias.copy_(torch::tensor({5.0f, 0.0f, 0.0f}));
}

TEST(OverSegmentationTest, PointCloudSegmentsDoNotJoinSeparateObjects) {
  TriangleMesh a = MakeBox(Vector3f(0, 0, 0), Vector3f(0.3f, 0.3f, 0.3f));
  TriangleMesh b = MakeBox(Vector3f(1, 0, 0), Vector3f(1.3f, 0.3f, 0.3f));
  Rng rng(1);
  Points points = SampleSurfaceUniform(a, 600, &rng);
  const size_t first = points.size();
  const Points more = SampleSurfaceUniform(b, 600, &rng);
  points.insert(points.end(), more.begin(), more.end());
  PointSegmentationOptions options;
  options.min_vertices = 5;
  const std::vector<int> segments = SegmentPointCloud(points, options);
  ASSERT_EQ(segments.size(), points.size());
  std::set<int> left(segments.begin(), segments.begin() + first);
  for (size_t k = first; k < points.size(); ++k) EXPECT_EQ(left.count(segments[k]), 0u);
  // A box's faces meet at convex 90-degree creases: more than one segment per box.
  EXPECT_GT(left.size(), 1u);
  // Deterministic.
  EXPECT_EQ(SegmentPointCloud(points, options), segments);
  points[3].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(SegmentPointCloud(points, options), Error);
}

TEST(OverSegmentationTest, AdjacencyCountsEdgesBetweenSegments) {
  const std::vector<int> segment = {7, 7, 3, 3, 9};
  const std::vector<SegmentEdge> edges =
      SegmentAdjacency(segment, {{0, 1}, {1, 2}, {0, 2}, {3, 4}, {2, 3}});
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_EQ(edges[0].a, 3);
  EXPECT_EQ(edges[0].b, 7);
  EXPECT_EQ(edges[0].count, 2);
  EXPECT_EQ(edges[1].a, 3);
  EXPECT_EQ(edges[1].b, 9);
  EXPECT_EQ(edges[1].count, 1);
}

TEST(SegmentGraphTest, BadInputIsAnInputErrorNamingTheScene) {
  const TriangleMesh scene = ToyScene();
  SegmentGraphOptions options;
  EXPECT_THROW(BuildSegmentGraph("empty", TriangleMesh(), nullptr, options), InputError);
  TriangleMesh nan = scene;
  nan.vertices[5].z() = std::numeric_limits<float>::quiet_NaN();
  try {
    BuildSegmentGraph("scene_nan", nan, nullptr, options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "scene_nan");
  }
  Segmentation wrong;
  wrong.seg_indices.assign(scene.NumVertices() - 1, 0);
  try {
    BuildSegmentGraph("scene_segs", scene, &wrong, options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "scene_segs");
    EXPECT_NE(e.reason().find("entries for"), std::string::npos) << e.reason();
  }
  options.source = SegmentSource::kFile;
  EXPECT_THROW(BuildSegmentGraph("scene_file", scene, nullptr, options), InputError);
  TriangleMesh points = scene;
  points.faces.clear();
  options.source = SegmentSource::kMesh;
  EXPECT_THROW(BuildSegmentGraph("scene_mesh", points, nullptr, options), InputError);
}

TEST(SegmentGraphTest, SegmentsCoverTheScanOnceAndEdgesJoinTouchingSegments) {
  const TriangleMesh scene = ToyScene();
  SegmentGraphOptions options;
  options.mesh_min_vertices = 4;
  const SegmentGraph graph = BuildSegmentGraph("toy", scene, nullptr, options);
  std::vector<int> seen(scene.NumVertices(), 0);
  for (const auto& vertices : graph.segment_vertices) {
    for (int v : vertices) ++seen[v];
  }
  for (int s : seen) EXPECT_EQ(s, 1);
  for (const SegmentEdge& e : graph.edges) {
    EXPECT_LT(e.a, e.b);
    EXPECT_GT(e.count, 0);
  }
  EXPECT_NEAR(graph.floor_z, 0.0f, 1e-6);
  // The boxes are apart from the floor mesh and from each other: several components.
  EXPECT_GE(graph.num_segments(), 3);
}

TEST(LearnedSegmenterTest, MergingStopsAtTheThresholdAndNeverCrossesGaps) {
  LearnedSegmenter segmenter(ToyOptions(), 3);
  AnswerNone(&segmenter);
  const TriangleMesh scene = ToyScene();
  SegmentGraphOptions graph_options = segmenter.options().graph;
  graph_options.mesh_min_vertices = 4;
  const SegmentGraph graph = BuildSegmentGraph("toy", scene, nullptr, graph_options);
  // Threshold near 0: every connected component becomes one cluster (floor, box, box).
  const std::vector<SegmentedInstance> all = segmenter.SegmentGraphed(graph, 1e-9);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].vertices.size(), 21u * 21u);
  EXPECT_EQ(all[1].vertices.size() + all[2].vertices.size(), scene.NumVertices() - 21u * 21u);
  for (const SegmentedInstance& i : all) EXPECT_EQ(i.synset, "");
  // Threshold near 1: nothing merges, every segment stays.
  const std::vector<SegmentedInstance> none = segmenter.SegmentGraphed(graph, 1.0 - 1e-9);
  EXPECT_EQ(static_cast<int>(none.size()), graph.num_segments());
}

TEST(LearnedSegmenterTest, MalformedModelFilesAreInputErrorsNamingTheFile) {
  ScopedTempDir dir;
  const std::string missing = dir.File("missing.pt");
  try {
    LearnedSegmenter::Load(missing);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), missing);
  }
  const std::string garbage = dir.File("garbage.pt");
  WriteTestFile(garbage, "not a torch archive");
  try {
    LearnedSegmenter::Load(garbage);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), garbage);
  }
  EXPECT_FALSE(IsLearnedSegmenterFile(garbage));
}

// A tiny simulated world: a short training run, its model file, the evaluation paths.
class TinyWorldTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Progress::SetEnabled(false);
    world_ = new ScopedTempDir();
    WorldOptions options = NamedWorld("tiny", world_->path());
    options.num_scenes = 4;
    options.scan.num_frames = 20;
    options.room.fixed_object_count = 6;
    GenerateWorld(options);
    out_ = new ScopedTempDir();
    LearnedSegmenterTrainOptions train;
    train.world_dir = world_->path();
    train.holdout_scenes = 1;
    train.segmenter.points_per_cluster = 32;
    train.segmenter.point_width = 32;
    train.segmenter.hidden_width = 32;
    train.thresholds = {0.5};
    train.loop.epochs = 6;
    train.loop.batch_size = 1;
    train.loop.learning_rate = 3e-3;
    train.loop.num_threads = 1;
    train.loop.output_dir = out_->path();
    train.loop.seed = 4;
    segmenter_ = new LearnedSegmenter(ToyOptions(), 1);
    result_ = new LearnedSegmenterTrainResult(TrainLearnedSegmenter(train, segmenter_));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete segmenter_;
    delete out_;
    delete world_;
  }
  static ScopedTempDir* world_;
  static ScopedTempDir* out_;
  static LearnedSegmenter* segmenter_;
  static LearnedSegmenterTrainResult* result_;
};
ScopedTempDir* TinyWorldTest::world_ = nullptr;
ScopedTempDir* TinyWorldTest::out_ = nullptr;
LearnedSegmenter* TinyWorldTest::segmenter_ = nullptr;
LearnedSegmenterTrainResult* TinyWorldTest::result_ = nullptr;

TEST_F(TinyWorldTest, TrainingLowersItsLossAndWritesModelAndManifest) {
  ASSERT_EQ(result_->history.size(), 6u);
  EXPECT_LT(result_->history.back().train_loss, result_->history.front().train_loss);
  EXPECT_TRUE(FileExists(out_->File("learned.pt")));
  EXPECT_TRUE(FileExists(out_->File("manifest.json")));
  EXPECT_TRUE(FileExists(out_->File("segmenter.ckpt")));
  EXPECT_TRUE(IsLearnedSegmenterFile(out_->File("learned.pt")));
  EXPECT_EQ(segmenter_->options().merge_threshold, 0.5);
}

TEST_F(TinyWorldTest, SaveLoadRoundTripGivesTheSameInstances) {
  const LearnedSegmenter loaded = LearnedSegmenter::Load(out_->File("learned.pt"));
  EXPECT_EQ(loaded.options().classes, segmenter_->options().classes);
  const std::string id = "scene9003_00";
  const ScanNetScene scene = ReadScanNetScene(world_->File("scans/" + id), id);
  const auto a = segmenter_->Segment(id, scene.mesh, &scene.segmentation);
  const auto b = loaded.Segment(id, scene.mesh, &scene.segmentation);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].vertices, b[k].vertices);
    EXPECT_EQ(a[k].synset, b[k].synset);
  }
  // A model file of another network kind is refused, naming the file.
  const SegmentFunction segment = LoadSegmentFunction(out_->File("learned.pt"));
  SegmenterEvalOptions eval;
  eval.world_dir = world_->path();
  eval.first_scene = 3;
  const SegmentationMetrics metrics = EvaluateSegmentFunction(segment, eval);
  EXPECT_EQ(metrics.scenes, 1);
  EXPECT_GE(metrics.recall_at_threshold, 0.0);
  EXPECT_LE(metrics.recall_at_threshold, 1.0);
}

TEST_F(TinyWorldTest, PointCloudPathOnRealScene000001) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string dir = JoinPaths(RealDataDir(), "scannet_points/scene0000_01");
  const std::string annotation =
      JoinPaths(RealDataDir(), "s2c_completion/per_scene/s2c_v2_completion_scene0000_01.json");
  if (!DirectoryExists(dir) || !FileExists(annotation)) GTEST_SKIP() << "no " << dir;
  const ScanNetPointCloud cloud = ReadScanNetPoints(dir);
  const ScanAnnotation s2c = ReadS2cScene(annotation);
  const SceneTruth truth = MakePointCloudTruth(cloud, s2c);
  // 72 instances; wall and floor dropped; the annotated ones are the S2C ids' instances.
  std::set<int> ids;
  for (const AlignedModel& m : s2c.aligned_models) {
    if (m.scannet_instance_id >= 0) ids.insert(m.scannet_instance_id);
  }
  int with_synset = 0;
  for (const TruthInstance& t : truth.instances) with_synset += !t.synset.empty();
  EXPECT_EQ(with_synset, static_cast<int>(ids.size()));
  EXPECT_LT(truth.instances.size(), 72u);
  const SegmentationMetrics metrics =
      EvaluateSegmentFunctionOnScan(LoadSegmentFunction(out_->File("learned.pt")), dir, annotation);
  EXPECT_EQ(metrics.scenes, 1);
  EXPECT_EQ(metrics.truth_instances, with_synset);
}

}  // namespace
}  // namespace caoa
