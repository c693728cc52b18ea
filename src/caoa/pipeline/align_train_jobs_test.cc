// The training and evaluation jobs of SEM, OCAM and retrieval (`caoa train sem|ocam|retrieval`,
// `caoa eval-pose`) on a two-scene simulated world and its S2C-Completion dataset, and the export
// of their checkpoints (align/export_weights.h).
#include "caoa/pipeline/align_train_jobs.h"

#include <gtest/gtest.h>

#include "caoa/align/embedding_cache.h"
#include "caoa/align/export_weights.h"
#include "caoa/dataset/s2c_builder.h"
#include "caoa/dataset/storage.h"
#include "caoa/io/cad_library.h"
#include "caoa/testing/testing.h"
#include "caoa/testing/tiny_world.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"

namespace caoa {
namespace {

TrainLoopOptions TinyLoop(const std::string& out) {
  TrainLoopOptions loop;
  loop.epochs = 1;
  loop.batch_size = 4;
  loop.learning_rate = 1e-3;
  loop.num_threads = 1;
  loop.resume = false;
  loop.output_dir = out;
  return loop;
}

OcamOptions TinyOcam() {
  OcamOptions model;
  model.grid_resolution = 16;
  model.base_channels = 4;
  model.feature_dim = 32;
  model.head_hidden = 32;
  model.chamfer_points = 64;
  return model;
}

// One tiny world with its dataset, and a SEM trained on its library, for the whole binary.
class AlignTrainJobsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Progress::SetEnabled(false);
    dir_ = new ScopedTempDir();
    TinyWorldOptions world;
    world.world_dir = dir_->File("world");
    world.dataset_dir = dir_->File("dataset");
    world.target_points = 256;
    world.test_fraction = 0.5;
    BuildTinyWorldAndDataset(world);

    SemTrainJobOptions sem;
    sem.data = Data();
    sem.data.dataset_dir.clear();
    sem.train.model = SemOptions::Tiny();
    sem.train.loop = TinyLoop(dir_->File("sem"));
    sem_ = new SemTrainJobResult(RunSemTrainJob(sem));
  }
  static void TearDownTestSuite() {
    delete sem_;
    delete dir_;
    sem_ = nullptr;
    dir_ = nullptr;
  }

  static AlignDataOptions Data() {
    AlignDataOptions data;
    data.library = dir_->File("world/shapenet");
    data.dataset_dir = dir_->File("dataset");
    data.dataset_name = "tiny";
    data.use_partial = true;
    data.cad_points = 256;
    return data;
  }

  static ScopedTempDir* dir_;
  static SemTrainJobResult* sem_;
};
ScopedTempDir* AlignTrainJobsTest::dir_ = nullptr;
SemTrainJobResult* AlignTrainJobsTest::sem_ = nullptr;

TEST_F(AlignTrainJobsTest, SemJobValidatesOnTheTestModelsAndCachesEveryModel) {
  const std::vector<CadLibraryEntry> entries = ListCadLibrary(dir_->File("world/shapenet"));
  int test_models = 0;
  for (const CadLibraryEntry& entry : entries) test_models += entry.split == "test";
  EXPECT_EQ(sem_->validation.count, test_models);
  EXPECT_EQ(sem_->embedding_cache, dir_->File("sem/sem_embeddings.bin"));
  EXPECT_EQ(EmbeddingCache::Load(sem_->embedding_cache).size(), entries.size());
  EXPECT_TRUE(FileExists(dir_->File("sem/sem.ckpt")));
  EXPECT_TRUE(FileExists(dir_->File("sem/sem_curve.png")));
}

TEST_F(AlignTrainJobsTest, OcamJobWithSemThenPoseEvalOfItsCheckpoint) {
  OcamTrainJobOptions ocam;
  ocam.data = Data();
  ocam.data.sem_checkpoint = dir_->File("sem/sem.ckpt");
  ocam.train.model = TinyOcam();
  ocam.train.loop = TinyLoop(dir_->File("ocam"));
  const OcamTrainJobResult trained = RunOcamTrainJob(ocam);
  ASSERT_GT(trained.validation.count, 0);
  EXPECT_TRUE(FileExists(dir_->File("ocam/ocam_curve.png")));

  PoseEvalJobOptions eval;
  eval.data = Data();
  eval.checkpoint = dir_->File("ocam/ocam.ckpt");
  // The OCAM was trained with SEM vectors: without a SEM checkpoint it cannot be evaluated.
  EXPECT_THROW(RunPoseEvalJob(eval), InputError);
  eval.data.sem_checkpoint = dir_->File("sem/sem.ckpt");
  const PoseErrorSummary summary = RunPoseEvalJob(eval);
  // The final weights on the same test split as the training's own validation.
  EXPECT_EQ(summary.count, trained.validation.count);
  EXPECT_EQ(summary.errors.size(), static_cast<size_t>(summary.count));

  // The checkpoint exports as OCAM weights; a SEM checkpoint as SEM; other files are refused.
  EXPECT_EQ(ExportWeights(dir_->File("ocam/ocam.ckpt"), dir_->File("export/ocam.pt")), "ocam");
  EXPECT_EQ(ExportWeights(dir_->File("sem/sem.ckpt"), dir_->File("export/sem.pt")), "sem");
  EXPECT_THROW(ExportWeights(sem_->embedding_cache, dir_->File("export/x.pt")), InputError);
  EXPECT_THROW(ExportWeights(dir_->File("sem/sem.ckpt"), dir_->File("export")), InputError);
}

TEST_F(AlignTrainJobsTest, RetrievalJobWritesTheIndexAndScoresBothPools) {
  RetrievalTrainJobOptions retrieval;
  retrieval.data = Data();
  retrieval.data.max_samples = 4;
  retrieval.train.model.num_points = 256;
  retrieval.train.model.embedding_dim = 32;
  retrieval.train.model.widths = {32, 64};
  retrieval.train.loop = TinyLoop(dir_->File("retrieval"));
  const RetrievalTrainJobResult result = RunRetrievalTrainJob(retrieval);
  ASSERT_EQ(result.pools.size(), 2u);
  EXPECT_EQ(result.pools[0].pool, "whole library");
  EXPECT_EQ(result.pools[1].pool, "same category");
  for (const RetrievalPoolResult& pool : result.pools) {
    EXPECT_GT(pool.metrics.count, 0);
    EXPECT_LE(pool.metrics.count, 4);
    EXPECT_LE(pool.metrics.top1_exact, pool.metrics.top5_exact);
  }
  // A smaller pool of the same category ranks the annotated model at least as high.
  EXPECT_GE(result.pools[1].metrics.top5_exact, result.pools[0].metrics.top5_exact);
  EXPECT_TRUE(FileExists(dir_->File("retrieval/retrieval_embeddings.bin")));
  EXPECT_EQ(ExportWeights(dir_->File("retrieval/retrieval.ckpt"), dir_->File("export/r.pt")),
            "retrieval");
}

TEST_F(AlignTrainJobsTest, BadDataOptionsAreRefusedBeforeAnyOutput) {
  OcamTrainJobOptions ocam;
  ocam.data = Data();
  ocam.data.capcm_weights = dir_->File("sem/sem.ckpt");  // Exists, but not with --use-partial.
  ocam.train.model = TinyOcam();
  ocam.train.loop = TinyLoop(dir_->File("refused"));
  EXPECT_THROW(RunOcamTrainJob(ocam), InputError);
  ocam.data = Data();
  ocam.data.cad_points = 8;
  EXPECT_THROW(RunOcamTrainJob(ocam), InputError);
  ocam.data = Data();
  ocam.data.library = dir_->File("no_library");
  EXPECT_THROW(RunOcamTrainJob(ocam), InputError);
  EXPECT_FALSE(DirectoryExists(dir_->File("refused")));
}

}  // namespace
}  // namespace caoa
