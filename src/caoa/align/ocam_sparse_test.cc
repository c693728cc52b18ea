// OCAM on the sparse MinkowskiFCNN backbone (OcamOptions::backbone "sparse"): forward shapes and
// determinism, the pose loss of a known pose, checkpoints with the backbone options, the dense
// files of before, and a tiny training run.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "caoa/align/ocam.h"
#include "caoa/align/point_prep.h"
#include "caoa/nn/runtime.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"

namespace caoa {
namespace {

// One LibTorch thread: the sparse engine's many small operators spend most of their time
// waiting for OpenMP threads on a loaded 2-core machine (the training test took 35 s with two
// threads at load 9, a few seconds with one). The count of before is restored.
class SparseOcamTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { Progress::SetEnabled(false); }
  void SetUp() override {
    threads_before_ = torch::get_num_threads();
    ConfigureTorchThreads(1);
  }
  void TearDown() override { ConfigureTorchThreads(threads_before_); }
  int threads_before_ = 1;
};

OcamOptions SparseOptions(bool use_sem) {
  OcamOptions options;
  options.backbone = "sparse";
  options.backbone_config = "compact";
  options.feature_dim = 64;
  options.head_hidden = 64;
  options.sem_dim = 8;
  options.use_sem = use_sem;
  options.chamfer_points = 128;
  return options;
}

OcamExample Example(const std::string& category, uint64_t seed, double angle, int sem_dim) {
  const CadModel model = GenerateCadModel(category, seed);
  const Pose9 pose(Eigen::Vector3d(0.2 * seed, 0.1, -0.3), RotationAboutY(angle),
                   Eigen::Vector3d::Constant(0.7 + 0.02 * seed));
  OcamExample example;
  example.key = model.Key();
  example.cad = SampleMeshPoints(model.mesh, 512, seed);
  example.object = TransformedPoints(pose.Matrix(), SampleMeshPoints(model.mesh, 512, seed + 99));
  example.scan_from_cad = pose;
  example.symmetry = model.symmetry;
  for (int i = 0; i < sem_dim; ++i) example.sem_embedding.push_back(std::cos(0.3f * i + seed));
  return example;
}

bool SamePose(const Pose9& a, const Pose9& b, double tolerance) {
  return (a.translation - b.translation).norm() <= tolerance &&
         (a.scale - b.scale).norm() <= tolerance &&
         a.rotation.angularDistance(b.rotation) <= tolerance;
}

TEST_F(SparseOcamTest, ForwardIsDeterministicPerObjectAndValidatesInputs) {
  const AlignmentNet net(SparseOptions(true), 3);
  EXPECT_EQ(net.options().backbone, "sparse");
  const OcamExample a = Example("chair", 1, 0.4, 8), b = Example("table", 2, 1.1, 8);
  const Pose9 first = net.Predict(a.object, a.cad, a.sem_embedding);
  EXPECT_TRUE(first.IsFinite());
  EXPECT_TRUE((first.scale.array() > 0).all());
  // Bit-identical when repeated, and (eval mode: batch norm's running statistics, pooling per
  // set) the same object alone or in a batch.
  const Pose9 again = net.Predict(a.object, a.cad, a.sem_embedding);
  EXPECT_EQ(first.translation, again.translation);
  EXPECT_EQ(first.scale, again.scale);
  const std::vector<Pose9> batch = net.PredictBatch(
      {{&b.object, &b.cad, &b.sem_embedding}, {&a.object, &a.cad, &a.sem_embedding}});
  ASSERT_EQ(batch.size(), 2u);
  EXPECT_TRUE(SamePose(batch[1], first, 1e-4));
  EXPECT_FALSE(SamePose(batch[0], first, 1e-4));
  // Compact MinkowskiFCNN (1.7 M parameters with a 64-wide last layer) and the heads.
  EXPECT_GT(net.NumParameters(), 1'500'000);
  EXPECT_GT(net.LastMultiplyAddsPerObject(), 1'000'000);
  EXPECT_THROW(net.Predict(a.object, a.cad, std::vector<float>(5, 0.0f)), Error);
  EXPECT_THROW(net.Predict({}, a.cad, a.sem_embedding), Error);
  EXPECT_THROW(net.Predict(a.object, {}, a.sem_embedding), Error);
  OcamOptions bad = SparseOptions(true);
  bad.backbone = "dense-ish";
  EXPECT_THROW(AlignmentNet{bad}, Error);
  bad = SparseOptions(true);
  bad.backbone_config = "huge";
  EXPECT_THROW(AlignmentNet{bad}, Error);
  bad = SparseOptions(true);
  bad.voxel_size = 0.0f;
  EXPECT_THROW(AlignmentNet{bad}, Error);
}

TEST_F(SparseOcamTest, KnownPoseGivesZeroPoseLossAndTheNetworksGuessDoesNot) {
  // The loss is the one of the dense network (ComputeOcamLoss): zero at the truth when the
  // object is the CAD moved by it, positive for the untrained sparse network's prediction.
  const CadModel model = GenerateCadModel("chair", 5);
  OcamExample example;
  example.cad = SampleMeshPoints(model.mesh, 512, 1);
  example.scan_from_cad =
      Pose9(Eigen::Vector3d(1, 2, 0.5), RotationAboutY(0.9), Eigen::Vector3d(0.6, 0.7, 0.8));
  example.object = TransformedPoints(example.scan_from_cad.Matrix(), example.cad);
  const OcamLossTerms exact =
      ComputeOcamLoss(example.scan_from_cad, example, OcamLossOptions(), 512);
  EXPECT_NEAR(exact.total, 0.0, 1e-6);
  const AlignmentNet net(SparseOptions(false), 2);
  const Pose9 guess = net.Predict(example.object, example.cad);
  EXPECT_GT(ComputeOcamLoss(guess, example, OcamLossOptions(), 512).total, 0.01);
}

OcamTrainOptions TinyTraining(const std::string& out, int epochs) {
  OcamTrainOptions options;
  options.model = SparseOptions(true);
  options.loop.epochs = epochs;
  options.loop.batch_size = 4;
  options.loop.learning_rate = 1e-3;
  options.loop.min_learning_rate = 1e-3;
  options.loop.output_dir = out;
  options.loop.num_threads = 1;  // The loop sets the thread count (the fixture restores it).
  options.augment_rotation = false;
  return options;
}

std::vector<OcamExample> TinyData() {
  std::vector<OcamExample> examples;
  const std::vector<std::string> categories = {"chair", "table", "sofa", "cabinet"};
  for (int i = 0; i < 8; ++i) examples.push_back(Example(categories[i % 4], 10 + i, 0.4 * i, 8));
  return examples;
}

TEST_F(SparseOcamTest, TrainingStepsReduceTheLoss) {
  const OcamTrainResult result = TrainOcam(TinyData(), {}, TinyTraining("", 10));
  ASSERT_EQ(result.history.size(), 10u);
  EXPECT_LT(result.history.back().train_loss, 0.7 * result.history.front().train_loss);
}

TEST_F(SparseOcamTest, CheckpointKeepsTheBackboneOptionsAndReloads) {
  ScopedTempDir dir;
  OcamTrainOptions options = TinyTraining(dir.path(), 1);
  options.model.voxel_size = 0.06f;
  const std::vector<OcamExample> data = TinyData();
  const OcamTrainResult trained = TrainOcam(data, {}, options);
  const AlignmentNet loaded = AlignmentNet::Load(dir.File("ocam.ckpt"));
  EXPECT_EQ(loaded.options().backbone, "sparse");
  EXPECT_EQ(loaded.options().backbone_config, "compact");
  EXPECT_FLOAT_EQ(loaded.options().voxel_size, 0.06f);
  EXPECT_EQ(loaded.NumParameters(), trained.net.NumParameters());
  const Pose9 a = trained.net.Predict(data[0].object, data[0].cad, data[0].sem_embedding);
  const Pose9 b = loaded.Predict(data[0].object, data[0].cad, data[0].sem_embedding);
  EXPECT_TRUE(SamePose(a, b, 1e-6));
  // Exported weights (Save) read back the same.
  loaded.Save(dir.File("weights.pt"));
  EXPECT_TRUE(SamePose(AlignmentNet::Load(dir.File("weights.pt"))
                           .Predict(data[0].object, data[0].cad, data[0].sem_embedding),
                       b, 1e-6));
  // Resuming that checkpoint with another backbone is refused, naming the file.
  OcamTrainOptions other = TinyTraining(dir.path(), 2);
  other.model.backbone = "dense";
  other.model.grid_resolution = 16;
  EXPECT_THROW(TrainOcam(data, {}, other), InputError);
  other.model = options.model;
  other.model.backbone_config = "paper";
  EXPECT_THROW(TrainOcam(data, {}, other), InputError);
}

TEST_F(SparseOcamTest, DenseWeightsOfBeforeStillLoadAsDense) {
  const std::string shipped = std::string(CAOA_SOURCE_DIR) + "/models/caoa/ocam_no_sem.pt";
  if (!FileExists(shipped)) GTEST_SKIP() << shipped << " absent";
  const AlignmentNet net = AlignmentNet::Load(shipped);
  EXPECT_EQ(net.options().backbone, "dense");
  EXPECT_EQ(net.options().grid_resolution, 32);
  const OcamExample e = Example("chair", 3, 0.2, net.options().sem_dim);
  EXPECT_TRUE(net.Predict(e.object, e.cad, e.sem_embedding).IsFinite());
  // A dense network written now keeps the option names of before (no backbone entries), so its
  // files compare equal to old ones on resume.
  ScopedTempDir dir;
  net.Save(dir.File("dense.pt"));
  const AlignmentNet again = AlignmentNet::Load(dir.File("dense.pt"));
  EXPECT_EQ(again.options().backbone, "dense");
  EXPECT_TRUE(SamePose(again.Predict(e.object, e.cad, e.sem_embedding),
                       net.Predict(e.object, e.cad, e.sem_embedding), 1e-6));
}

}  // namespace
}  // namespace caoa
