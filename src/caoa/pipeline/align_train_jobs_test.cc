// The training and evaluation jobs of SEM, OCAM and retrieval (`caoa train sem|ocam|retrieval`,
// `caoa eval-pose`) on a two-scene simulated world and its S2C-Completion dataset, and the export
// of their checkpoints (align/export_weights.h).
#include "caoa/pipeline/align_train_jobs.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "caoa/align/embedding_cache.h"
#include "caoa/align/export_weights.h"
#include "caoa/capcm/model.h"
#include "caoa/dataset/s2c_builder.h"
#include "caoa/dataset/storage.h"
#include "caoa/io/cad_library.h"
#include "caoa/io/json.h"
#include "caoa/sim/synthetic_builder.h"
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
  // `caoa eval-sem` on the trained weights gives the training's own validation.
  SemEvalJobOptions eval;
  eval.data = Data();
  eval.data.dataset_dir.clear();
  eval.weights = dir_->File("sem/sem.ckpt");
  const SemEvalJobResult scored = RunSemEvalJob(eval);
  EXPECT_EQ(scored.architecture, "transformer");
  EXPECT_EQ(scored.metrics.count, sem_->validation.count);
  EXPECT_DOUBLE_EQ(scored.metrics.accuracy, sem_->validation.accuracy);
  EXPECT_DOUBLE_EQ(scored.metrics.f1, sem_->validation.f1);
  eval.weights = dir_->File("sem/missing.ckpt");
  EXPECT_THROW(RunSemEvalJob(eval), InputError);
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

TEST_F(AlignTrainJobsTest, RetrievalEvalScoresTheHeldOutQueriesWithinTheirCategory) {
  RetrievalTrainJobOptions retrieval;
  retrieval.data = Data();
  retrieval.data.max_samples = 6;
  retrieval.train.model.num_points = 128;
  retrieval.train.model.embedding_dim = 16;
  retrieval.train.model.widths = {16, 32};
  retrieval.train.loop = TinyLoop(dir_->File("retrieval_eval"));
  RunRetrievalTrainJob(retrieval);

  RetrievalEvalJobOptions eval;
  eval.data = Data();
  eval.weights = dir_->File("retrieval_eval/retrieval.ckpt");
  eval.output_json = dir_->File("retrieval_eval/eval.json");
  const RetrievalEvalJobResult result = RunRetrievalEvalJob(eval);

  // The queries: every test sample whose model is in the library (no val split here).
  std::map<std::string, std::string> category_of;
  std::map<std::string, int> models_of_category;
  for (const CadLibraryEntry& entry : ListCadLibrary(Data().library)) {
    category_of[entry.Key()] = entry.category;
    ++models_of_category[entry.category];
  }
  std::map<std::string, int> queries_of_category;
  std::set<std::string> query_models;
  int train_samples = 0;
  const DatasetReader reader = DatasetReader::Open(Data().dataset_dir, Data().dataset_name);
  for (size_t i = 0; i < reader.size(); ++i) {
    const std::string key = reader.entry(i).catid_cad + "_" + reader.entry(i).id_cad;
    if (!category_of.count(key)) continue;
    if (reader.entry(i).split == "train") ++train_samples;
    if (reader.entry(i).split != "test") continue;
    ++queries_of_category[category_of[key]];
    query_models.insert(key);
  }
  int queries = 0;
  for (const auto& [category, count] : queries_of_category) queries += count;
  ASSERT_GT(queries, 0);
  ASSERT_EQ(result.pools.size(), 2u);
  EXPECT_EQ(result.pools[0].pool, "whole library");
  EXPECT_EQ(result.pools[1].pool, "same category");
  EXPECT_EQ(result.pools[0].metrics.count, queries);
  EXPECT_EQ(result.query_models, static_cast<int>(query_models.size()));
  EXPECT_EQ(result.library_models, static_cast<int>(category_of.size()));
  // The same-category pool holds only the query's category, and ranks its own model at least as
  // high as the whole library does.
  const RetrievalMetrics& same = result.pools[1].metrics;
  EXPECT_DOUBLE_EQ(same.top1_category, 1.0);
  EXPECT_GE(same.top1_exact, result.pools[0].metrics.top1_exact);
  EXPECT_GE(same.top5_exact, result.pools[0].metrics.top5_exact);
  EXPECT_LE(same.top1_exact, same.top5_exact);
  // One row per category, partitioning the queries; chance is k over the category's models.
  ASSERT_EQ(result.categories.size(), queries_of_category.size());
  double chance1 = 0.0;
  for (const RetrievalCategoryResult& row : result.categories) {
    EXPECT_EQ(row.metrics.count, queries_of_category[row.category]) << row.category;
    EXPECT_EQ(row.library_models, models_of_category[row.category]) << row.category;
    EXPECT_DOUBLE_EQ(row.chance_top1, 1.0 / row.library_models) << row.category;
    EXPECT_DOUBLE_EQ(row.chance_top5, std::min(1.0, 5.0 / row.library_models)) << row.category;
    chance1 += row.chance_top1 * row.metrics.count / queries;
  }
  EXPECT_NEAR(result.chance_top1, chance1, 1e-9);
  // The JSON holds the same numbers.
  const Json json = ReadJsonFile(eval.output_json);
  EXPECT_EQ(json["pools"]["same category"]["queries"].get<int>(), queries);
  EXPECT_DOUBLE_EQ(json["pools"]["same category"]["top5_exact"].get<double>(), same.top5_exact);
  EXPECT_TRUE(json["random_heading"].get<bool>());
  // Seeded: the same run gives the same numbers; the train split is another set of queries.
  EXPECT_DOUBLE_EQ(RunRetrievalEvalJob(eval).pools[1].metrics.top5_exact, same.top5_exact);
  eval.split = "train";
  eval.output_json.clear();
  ASSERT_GT(train_samples, 0);
  EXPECT_EQ(RunRetrievalEvalJob(eval).pools[0].metrics.count, train_samples);

  eval.split = "val";  // This dataset has no val samples.
  EXPECT_THROW(RunRetrievalEvalJob(eval), InputError);
  eval.split = "tset";
  EXPECT_THROW(RunRetrievalEvalJob(eval), InputError);
  eval.split = "held-out";
  eval.weights = dir_->File("retrieval_eval/missing.ckpt");
  EXPECT_THROW(RunRetrievalEvalJob(eval), InputError);
}

// SN-Indoor views of the real ShapeNet meshes of ../shared/data/real: an object-only dataset,
// whose samples take their split from the library given at evaluation, not from the build.
TEST(RetrievalOnRealMeshes, HeldOutModelsFollowTheLibrarySplits) {
  CAOA_REQUIRE_REAL_DATA();
  Progress::SetEnabled(false);
  ScopedTempDir dir;
  std::vector<CadModel> models =
      LoadCadModelsSkippingBroken(ListCadLibrary(JoinPaths(RealDataDir(), "shapenet")));
  ASSERT_EQ(models.size(), 6u);  // Four chairs, a table, a trash bin (the README).
  for (size_t i = 0; i < models.size(); ++i) models[i].split = i % 2 == 0 ? "train" : "test";
  const std::string library = dir.File("library");
  WriteCadLibrary(library, models);
  SyntheticDatasetOptions build;
  build.kind = DatasetKind::kSnIndoor;
  build.cad_root = library;
  build.out_dir = dir.File("data");
  build.name = "snindoor";
  build.views = 2;
  ASSERT_EQ(BuildSyntheticDataset(build), 12u);

  RetrievalOptions options;
  options.num_points = 128;
  options.embedding_dim = 16;
  options.widths = {16, 32};
  DescriptorNet(options, 3).Save(dir.File("untrained.pt"));
  RetrievalEvalJobOptions eval;
  eval.data.library = library;
  eval.data.dataset_dir = build.out_dir;
  eval.data.dataset_name = "snindoor";
  eval.data.use_partial = true;
  eval.data.cad_points = 256;
  eval.weights = dir.File("untrained.pt");
  RetrievalEvalJobResult result = RunRetrievalEvalJob(eval);
  EXPECT_EQ(result.pools[0].metrics.count, 6);  // Three held-out models, two views each.
  EXPECT_EQ(result.query_models, 3);
  // A chair query has the four chairs as candidates: chance 1/4 at top-1, certain at top-5.
  for (const RetrievalCategoryResult& row : result.categories) {
    if (row.category != "chair") continue;
    EXPECT_EQ(row.library_models, 4);
    EXPECT_DOUBLE_EQ(row.chance_top1, 0.25);
    EXPECT_DOUBLE_EQ(row.metrics.top5_exact, 1.0);
  }

  // Every model held out now: the same dataset gives twice the queries, without a rebuild.
  for (CadModel& model : models) model.split = "test";
  WriteCadLibrary(library, models);
  result = RunRetrievalEvalJob(eval);
  EXPECT_EQ(result.pools[0].metrics.count, 12);
  EXPECT_EQ(result.query_models, 6);
  // The table and the trash bin are alone in their categories: found at once.
  for (const RetrievalCategoryResult& row : result.categories) {
    if (row.library_models == 1) {
      EXPECT_DOUBLE_EQ(row.metrics.top1_exact, 1.0) << row.category;
    }
  }
}

// --completion-cache: the first evaluation completes the test split and writes the cache, the
// second reads it and scores the same; the cache without --capcm is refused.
TEST_F(AlignTrainJobsTest, PoseEvalReadsTheCapcmCompletionsFromItsCache) {
  CapcmModel::Create(CapcmNetworkOptions::Tiny(), 4).Save(dir_->File("capcm_tiny.pt"));
  OcamOptions model = TinyOcam();
  model.use_sem = false;
  AlignmentNet(model, 2).Save(dir_->File("cache_ocam.pt"));
  PoseEvalJobOptions eval;
  eval.data = Data();
  eval.data.use_partial = false;
  eval.data.capcm_weights = dir_->File("capcm_tiny.pt");
  eval.data.completion_cache = dir_->File("completions.bin");
  eval.checkpoint = dir_->File("cache_ocam.pt");
  const PoseErrorSummary first = RunPoseEvalJob(eval);
  ASSERT_GT(first.count, 0);
  const EmbeddingCache cache = EmbeddingCache::Load(eval.data.completion_cache);
  EXPECT_EQ(static_cast<int>(cache.size()), first.count);  // The test split alone.
  EXPECT_EQ(cache.dimension(), 3 * CapcmNetworkOptions::Tiny().output_points());
  const PoseErrorSummary second = RunPoseEvalJob(eval);
  ASSERT_EQ(second.count, first.count);
  EXPECT_EQ(second.translation_m.median, first.translation_m.median);
  EXPECT_EQ(second.rotation_deg.median, first.rotation_deg.median);
  eval.data.capcm_weights.clear();
  EXPECT_THROW(RunPoseEvalJob(eval), InputError);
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
