// Tests of the public (torch-free) alignment API: losses of known poses, symmetry, training
// steps on tiny synthetic data, retrieval, caches, checkpoints and pose evaluation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "caoa/align/embedding_cache.h"
#include "caoa/align/ocam.h"
#include "caoa/align/point_prep.h"
#include "caoa/align/pose_eval.h"
#include "caoa/align/retrieval.h"
#include "caoa/align/sem.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

class AlignTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { Progress::SetEnabled(false); }
};

CadModel FindModel(const std::string& category, Symmetry symmetry) {
  for (uint64_t seed = 1; seed < 400; ++seed) {
    CadModel model = GenerateCadModel(category, seed);
    if (model.symmetry == symmetry) return model;
  }
  ADD_FAILURE() << "no " << category << " with symmetry " << SymmetryLabel(symmetry);
  return GenerateCadModel(category, 1);
}

Pose9 ExamplePose() {
  return Pose9(Eigen::Vector3d(1.5, 0.4, -2.0), RotationAboutY(0.7),
               Eigen::Vector3d(0.8, 0.8, 0.8));
}

// An object made by posing the model and sub-sampling it (with its own sample, so that object
// and CAD points are different sets).
OcamExample MakeSyntheticExample(const CadModel& model, const Pose9& pose, uint64_t seed,
                                 int sem_dim) {
  OcamExample example;
  example.key = model.Key();
  example.cad = SampleMeshPoints(model.mesh, 1024, seed);
  example.object =
      TransformedPoints(pose.Matrix(), SampleMeshPoints(model.mesh, 1024, seed + 1000));
  example.scan_from_cad = pose;
  example.symmetry = model.symmetry;
  example.sem_embedding.assign(sem_dim, 0.0f);
  for (int i = 0; i < sem_dim; ++i) example.sem_embedding[i] = std::sin(0.1f * i + seed);
  return example;
}

TEST_F(AlignTest, KnownPoseGivesZeroPoseLoss) {
  const CadModel model = GenerateCadModel("chair", 3);
  OcamExample example;
  example.cad = SampleMeshPoints(model.mesh, 512, 1);
  example.scan_from_cad = ExamplePose();
  example.scan_from_cad.scale = Eigen::Vector3d(0.6, 0.9, 0.5);
  example.object = TransformedPoints(example.scan_from_cad.Matrix(), example.cad);
  const OcamLossTerms exact = ComputeOcamLoss(example.scan_from_cad, example, OcamLossOptions());
  EXPECT_LT(exact.total, 1e-6);
  EXPECT_LT(exact.chamfer, 1e-8);
  Pose9 shifted = example.scan_from_cad;
  shifted.translation.x() += 0.1;
  const OcamLossTerms off = ComputeOcamLoss(shifted, example, OcamLossOptions());
  EXPECT_GT(off.translation, 1e-3);
  EXPECT_GT(off.chamfer, 1e-4);
}

TEST_F(AlignTest, ChamferTermIsInvariantToTheModelsSymmetry) {
  const Pose9 pose = ExamplePose();
  Pose9 quarter_turn = pose;
  quarter_turn.rotation = pose.rotation * RotationAboutY(M_PI / 2);
  const CadModel square_table = FindModel("table", Symmetry::kRotate4);
  const OcamExample symmetric = MakeSyntheticExample(square_table, pose, 5, 0);
  const double at_truth = ComputeOcamLoss(pose, symmetric, OcamLossOptions()).chamfer;
  const double turned = ComputeOcamLoss(quarter_turn, symmetric, OcamLossOptions()).chamfer;
  EXPECT_NEAR(turned, at_truth, 0.25 * at_truth + 1e-5);
  // The pose L1 terms are not symmetry-aware; the Chamfer term is what tolerates the turn.
  EXPECT_GT(ComputeOcamLoss(quarter_turn, symmetric, OcamLossOptions()).rotation, 0.1);
  // A chair is not symmetric: the same turn costs many times more.
  const OcamExample chair = MakeSyntheticExample(FindModel("chair", Symmetry::kNone), pose, 5, 0);
  const double chair_truth = ComputeOcamLoss(pose, chair, OcamLossOptions()).chamfer;
  EXPECT_GT(ComputeOcamLoss(quarter_turn, chair, OcamLossOptions()).chamfer, 5 * chair_truth);
}

TEST_F(AlignTest, ObjectFrameRoundTripsPoses) {
  const Points object = {{0, 0, 0}, {2, 1, 0}, {1, 3, 2}};
  const ObjectFrame frame = ObjectFrame::FromPoints(object);
  const Pose9 pose = ExamplePose();
  const Pose9 back = frame.PoseFromFrame(frame.PoseToFrame(pose));
  EXPECT_LT((back.translation - pose.translation).norm(), 1e-5);
  EXPECT_LT((back.scale - pose.scale).norm(), 1e-5);
  EXPECT_NEAR(Aabb::FromPoints(frame.ToFrame(object)).Extent().norm(), 1.0, 1e-5);
  EXPECT_THROW(ObjectFrame::FromPoints({}), Error);
  EXPECT_THROW(ObjectFrame::FromPoints({{1, 1, 1}, {1, 1, 1}}), Error);
}

TEST_F(AlignTest, CadFrameTurnsUprightIntoTheScanConvention) {
  // The CAD up axis becomes the scan up axis; a chair's back (+Z in the CAD frame) goes to -Y.
  const Points turned = CadFrameUprightInScanConvention(
      {CadUpAxis(), Vector3f::UnitZ(), Vector3f::UnitX(), {0.3f, -0.2f, 0.7f}});
  ASSERT_EQ(turned.size(), 4u);
  EXPECT_LT((turned[0] - ScanUpAxis()).norm(), 1e-6);
  EXPECT_LT((turned[1] + Vector3f::UnitY()).norm(), 1e-6);
  EXPECT_LT((turned[2] - Vector3f::UnitX()).norm(), 1e-6);
  // A rotation, not a reflection: the same as a quarter turn about +X.
  const Points rotated =
      RotatedAboutAxis({{0.3f, -0.2f, 0.7f}}, Vector3f::UnitX(), M_PI / 2, Vector3f::Zero());
  EXPECT_LT((turned[3] - rotated[0]).norm(), 1e-6);
}

TEST_F(AlignTest, VoxelizationMarksOccupiedCells) {
  const VoxelGridOptions grid{8, 1.0f};
  std::vector<float> cells(512);
  EXPECT_EQ(VoxelizeOccupancy({{0.01f, 0.01f, 0.01f}, {0.02f, 0.02f, 0.02f}, {5, 5, 5}}, grid,
                              cells.data()),
            1);
  EXPECT_EQ(cells[(4 * 8 + 4) * 8 + 4], 1.0f);
}

TEST_F(AlignTest, PredictValidatesInputs) {
  OcamOptions options;
  options.grid_resolution = 16;
  const AlignmentNet net(options);
  const Points object = SampleMeshPoints(GenerateCadModel("table", 2).mesh, 256, 1);
  EXPECT_THROW(net.Predict(object, object, std::vector<float>(5, 0.0f)), Error);
  EXPECT_THROW(net.Predict({}, object, std::vector<float>(128, 0.0f)), Error);
  const Pose9 pose = net.Predict(object, object, std::vector<float>(128, 0.0f));
  EXPECT_TRUE(pose.IsFinite());
  EXPECT_TRUE((pose.scale.array() > 0).all());
  const SymmetryEncoder encoder;
  EXPECT_THROW(encoder.Embed({{0, 0, 0}, {1, 0, 0}}), Error);
  OcamOptions bad;
  bad.grid_resolution = 2;
  EXPECT_THROW(AlignmentNet{bad}, Error);
}

TEST_F(AlignTest, OcamTrainingStepsReduceTheLoss) {
  OcamTrainOptions options;
  options.model.grid_resolution = 16;
  options.model.base_channels = 8;
  options.model.feature_dim = 64;
  options.model.head_hidden = 64;
  options.model.sem_dim = 8;
  options.model.chamfer_points = 128;
  options.loop.epochs = 12;
  options.loop.batch_size = 4;
  options.loop.learning_rate = 1e-3;
  options.loop.min_learning_rate = 1e-3;
  options.augment_rotation = false;
  std::vector<OcamExample> train;
  const std::vector<std::string> categories = {"chair", "table", "sofa", "cabinet"};
  for (int i = 0; i < 8; ++i) {
    const CadModel model = GenerateCadModel(categories[i % 4], 10 + i);
    const Pose9 pose(Eigen::Vector3d(0.3 * i, 0.2, -0.1 * i), RotationAboutY(0.4 * i),
                     Eigen::Vector3d::Constant(0.6 + 0.05 * i));
    train.push_back(MakeSyntheticExample(model, pose, i, options.model.sem_dim));
  }
  const OcamTrainResult result = TrainOcam(train, {}, options);
  ASSERT_EQ(result.history.size(), 12u);
  EXPECT_LT(result.history.back().train_loss, 0.7 * result.history.front().train_loss);
}

TEST_F(AlignTest, OcamCheckpointResumesAndReloads) {
  ScopedTempDir dir;
  OcamTrainOptions options;
  options.model.grid_resolution = 16;
  options.model.base_channels = 4;
  options.model.feature_dim = 32;
  options.model.head_hidden = 32;
  options.model.use_sem = false;
  options.model.chamfer_points = 64;
  options.loss.use_chamfer = false;
  options.loop.epochs = 2;
  options.loop.batch_size = 2;
  options.loop.output_dir = dir.path();
  // The loop hands every epoch's records to the curve writer above it (resumed ones included).
  size_t curve_records = 0;
  options.loop.on_epoch_end = [&](const std::vector<EpochRecord>& h) { curve_records = h.size(); };
  std::vector<OcamExample> examples;
  for (int i = 0; i < 3; ++i) {
    examples.push_back(
        MakeSyntheticExample(GenerateCadModel("table", 20 + i), ExamplePose(), i, 0));
  }
  TrainOcam(examples, examples, options);
  options.loop.epochs = 3;
  const OcamTrainResult resumed = TrainOcam(examples, examples, options);
  ASSERT_EQ(resumed.history.size(), 3u);
  EXPECT_EQ(resumed.history[2].epoch, 3);
  EXPECT_EQ(resumed.validation.count, 3);
  EXPECT_EQ(curve_records, 3u);
  const std::string csv = ReadFileToString(dir.File("ocam_log.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);  // Header + 3 epochs.
  const AlignmentNet loaded = AlignmentNet::Load(dir.File("ocam.ckpt"));
  const Pose9 a = resumed.net.Predict(examples[0].object, examples[0].cad);
  const Pose9 b = loaded.Predict(examples[0].object, examples[0].cad);
  EXPECT_LT((a.translation - b.translation).norm(), 1e-6);
  EXPECT_THROW(SymmetryEncoder::Load(dir.File("ocam.ckpt")), InputError);
  WriteTestFile(dir.File("broken.ckpt"), "not a checkpoint");
  EXPECT_THROW(AlignmentNet::Load(dir.File("broken.ckpt")), InputError);
}

SemOptions TinySemOptions() { return SemOptions::Tiny(); }

std::vector<CadModel> MixedSymmetryModels() {
  std::vector<CadModel> models;
  for (uint64_t seed = 1; models.size() < 10 && seed < 60; ++seed) {
    models.push_back(GenerateCadModel(seed % 2 ? "table" : "chair", seed));
  }
  return models;
}

TEST_F(AlignTest, SemTrainingStepsReduceTheLoss) {
  SemTrainOptions options;
  options.model = TinySemOptions();
  options.loop.epochs = 20;
  options.loop.batch_size = 5;
  options.loop.learning_rate = 2e-3;
  options.loop.min_learning_rate = 2e-3;
  options.augment = false;
  const std::vector<SemExample> examples = MakeSemExamples(MixedSymmetryModels(), 256, 1);
  const SemTrainResult result = TrainSem(examples, examples, options);
  ASSERT_EQ(result.history.size(), 20u);
  EXPECT_LT(result.history.back().train_loss, 0.7 * result.history.front().train_loss);
  EXPECT_EQ(result.validation.count, 10);
  EXPECT_GE(result.validation.accuracy, 0.8);
  const SymmetryPrediction p = result.encoder.Classify(examples[0].cad_points);
  ASSERT_EQ(p.probabilities.size(), 1u);
  EXPECT_EQ(result.encoder.Embed(examples[0].cad_points).size(), 32u);
}

TEST_F(AlignTest, SemFourClassVariantPredictsFourProbabilities) {
  SemOptions options = TinySemOptions();
  options.task = SemTask::kFourClass;
  const SymmetryEncoder encoder(options);
  const SymmetryPrediction p =
      encoder.Classify(SampleMeshPoints(GenerateCadModel("table", 1).mesh, 300, 1));
  ASSERT_EQ(p.probabilities.size(), 4u);
  double sum = 0;
  for (float v : p.probabilities) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-5);
  EXPECT_EQ(SemClassOf(Symmetry::kRotate4, SemTask::kFourClass), 2);
  EXPECT_EQ(SemClassOf(Symmetry::kRotate4, SemTask::kBinary), 1);
}

TEST_F(AlignTest, SemEmbeddingCacheRoundTrips) {
  ScopedTempDir dir;
  const SymmetryEncoder encoder(TinySemOptions(), 3);
  const std::vector<CadModel> models = MixedSymmetryModels();
  const std::string path = dir.File("sem_cache.bin");
  const EmbeddingCache built = BuildSemEmbeddingCache(encoder, models, path);
  ASSERT_EQ(built.size(), models.size());
  const EmbeddingCache loaded = EmbeddingCache::Load(path);
  EXPECT_EQ(loaded.tag(), built.tag());
  EXPECT_EQ(loaded.entries(), built.entries());
  // Values match a direct embedding of the same points.
  const std::vector<SemExample> examples = MakeSemExamples({models[0]}, 256, 7);
  const std::vector<float> direct = encoder.Embed(examples[0].cad_points);
  const std::vector<float>& cached = *loaded.Find(models[0].Key());
  for (size_t i = 0; i < direct.size(); ++i) EXPECT_NEAR(cached[i], direct[i], 1e-5);
  // Other weights do not reuse the file.
  const SymmetryEncoder other(TinySemOptions(), 4);
  EXPECT_NE(BuildSemEmbeddingCache(other, models, path).tag(), built.tag());
  // Corruption is detected.
  std::string bytes = ReadFileToString(path);
  bytes[bytes.size() / 2] ^= 0x55;
  WriteTestFile(path, bytes);
  EXPECT_THROW(EmbeddingCache::Load(path), InputError);
  EXPECT_THROW(EmbeddingCache::Load(dir.File("missing.bin")), InputError);
}

TEST_F(AlignTest, RetrievalFindsTheModelItself) {
  std::vector<CadModel> models;
  for (const char* category : {"chair", "table", "sofa", "cabinet", "bookshelf"}) {
    for (uint64_t seed = 1; seed <= 4; ++seed) models.push_back(GenerateCadModel(category, seed));
  }
  RetrievalOptions options;
  options.num_points = 256;
  const DescriptorNet net(options);
  const std::vector<RetrievalLibraryItem> library = MakeRetrievalLibrary(models, 512, 3);
  ScopedTempDir dir;
  const RetrievalIndex index = BuildRetrievalIndex(net, library, dir.File("retrieval.bin"));
  ASSERT_EQ(index.size(), models.size());
  EXPECT_EQ(EmbeddingCache::Load(dir.File("retrieval.bin")).size(), models.size());
  for (const RetrievalLibraryItem& item : library) {
    const auto hits = index.Query(net.Embed(item.points), 5);
    ASSERT_EQ(hits.size(), 5u);
    EXPECT_EQ(hits[0].key, item.key);
    EXPECT_NEAR(hits[0].similarity, 1.0, 1e-4);
  }
  // Pools restrict the answers.
  RetrievalPool category_pool;
  category_pool.kind = RetrievalPool::Kind::kCategory;
  category_pool.category = "sofa";
  for (const RetrievalHit& hit : index.Query(net.Embed(library[0].points), 10, category_pool)) {
    EXPECT_EQ(hit.category, "sofa");
  }
  RetrievalPool candidates;
  candidates.kind = RetrievalPool::Kind::kCandidates;
  candidates.candidates = {library[3].key, library[7].key};
  const auto hits = index.Query(net.Embed(library[0].points), 5, candidates);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_NE(hits[0].key, library[0].key);
  std::vector<RetrievalExample> queries;
  for (const auto& item : library) queries.push_back({item.points, item.key, item.category});
  const RetrievalMetrics m =
      EvaluateRetrieval(net, index, queries, RetrievalPool::Kind::kWholeLibrary);
  EXPECT_EQ(m.top1_exact, 1.0);
  EXPECT_EQ(m.top1_category, 1.0);
}

TEST_F(AlignTest, RetrievalTrainingStepsReduceTheLoss) {
  std::vector<CadModel> models;
  for (const char* category : {"chair", "table", "sofa", "cabinet"}) {
    for (uint64_t seed = 1; seed <= 2; ++seed) models.push_back(GenerateCadModel(category, seed));
  }
  const std::vector<RetrievalLibraryItem> library = MakeRetrievalLibrary(models, 512, 3);
  std::vector<RetrievalExample> train;
  for (size_t i = 0; i < models.size(); ++i) {
    const Pose9 pose(Eigen::Vector3d(i, 0, 0), RotationAboutY(0.3 * i),
                     Eigen::Vector3d::Constant(1.0 + 0.1 * i));
    // A partial object: the posed model's samples with y above its lower part.
    Points object;
    for (const Vector3f& p : SampleMeshPoints(models[i].mesh, 800, 50 + i)) {
      if (p.y() > -0.3f) object.push_back(p);
    }
    train.push_back(
        {TransformedPoints(pose.Matrix(), object), models[i].Key(), models[i].category});
  }
  RetrievalTrainOptions options;
  options.model.num_points = 256;
  options.model.widths = {32, 64};
  options.loop.epochs = 25;
  options.loop.batch_size = 8;
  options.loop.learning_rate = 3e-3;
  options.loop.min_learning_rate = options.loop.learning_rate;
  options.augment_rotation = false;
  const RetrievalTrainResult result = TrainRetrieval(train, train, library, options);
  ASSERT_EQ(result.history.size(), 25u);
  EXPECT_LT(result.history.back().train_loss, 0.5 * result.history.front().train_loss);
  EXPECT_GE(result.validation.top5_exact, 0.5);
}

TEST_F(AlignTest, PoseEvaluationIsSymmetryAware) {
  const Pose9 truth = ExamplePose();
  Pose9 turned = truth;
  turned.rotation = truth.rotation * RotationAboutY(M_PI / 2);
  Pose9 far = truth;
  far.translation.x() += 0.5;
  const PoseErrorSummary s = EvaluatePoses({{truth, truth, Symmetry::kNone},
                                            {turned, truth, Symmetry::kRotate4},
                                            {turned, truth, Symmetry::kNone},
                                            {far, truth, Symmetry::kNone}});
  ASSERT_EQ(s.count, 4);
  EXPECT_NEAR(s.errors[1].rotation_deg, 0.0, 1e-3);
  EXPECT_NEAR(s.errors[2].rotation_deg, 90.0, 1e-3);
  EXPECT_NEAR(s.errors[3].translation_m, 0.5, 1e-6);
  EXPECT_DOUBLE_EQ(s.share_all, 0.5);
  EXPECT_DOUBLE_EQ(s.share_rotation, 0.75);
  EXPECT_DOUBLE_EQ(s.share_translation, 0.75);
  EXPECT_DOUBLE_EQ(s.share_scale, 1.0);
  EXPECT_FALSE(s.ToString().empty());
}

}  // namespace
}  // namespace caoa
