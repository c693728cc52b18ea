// SEM on Point Transformer V3 (SemArchitecture::kPtv3): forward shapes of the compact and paper
// configurations, a tiny training run, the checkpoint round trip (architecture options by name),
// the embedding cache, and the stand-in's files still loading as the stand-in.
#include <gtest/gtest.h>

#include "caoa/align/point_prep.h"
#include "caoa/align/sem.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"

namespace caoa {
namespace {

class SemPtv3Test : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { Progress::SetEnabled(false); }
};

std::vector<CadModel> MixedSymmetryModels() {
  std::vector<CadModel> models;
  for (uint64_t seed = 1; models.size() < 10 && seed < 60; ++seed) {
    models.push_back(GenerateCadModel(seed % 2 ? "table" : "chair", seed));
  }
  return models;
}

// A PTv3 SEM that trains in seconds: two stages (8, 16), 256 points.
SemOptions TinyPtv3() {
  SemOptions o = SemOptions::Ptv3Compact();
  o.num_points = 256;
  o.embedding_dim = 32;
  o.ptv3.channels = {8, 16};
  o.ptv3.depths = {1, 1};
  o.ptv3.num_heads = {2, 2};
  o.ptv3.patch_sizes = {48, 48};
  o.ptv3.grid_size = 0.06;
  return o;
}

TEST_F(SemPtv3Test, BothConfigurationsEmbedTo128AndClassify) {
  const Points points = SampleMeshPoints(GenerateCadModel("table", 1).mesh, 600, 1);
  std::vector<int64_t> parameters;
  for (SemOptions options : {SemOptions::Ptv3Compact(), SemOptions::Ptv3Paper()}) {
    options.num_points = 256;  // Tiny inputs; the widths and depths are the configuration's.
    const SymmetryEncoder encoder(options, 2);
    const std::vector<float> embedding = encoder.Embed(points);
    ASSERT_EQ(embedding.size(), 128u);
    EXPECT_EQ(encoder.Embed(points), embedding);  // Fixed orders at inference: deterministic.
    EXPECT_EQ(encoder.Classify(points).probabilities.size(), 1u);
    EXPECT_GT(encoder.MultiplyAddsPerObject({points}), 0.0);
    parameters.push_back(encoder.ParameterCount());
  }
  EXPECT_GT(parameters[1], 10 * parameters[0]);  // Paper: 38.8 M; compact: 0.92 M.
  SemOptions four = SemOptions::Ptv3Compact();
  four.task = SemTask::kFourClass;
  const SymmetryPrediction p = SymmetryEncoder(four, 2).Classify(points);
  ASSERT_EQ(p.probabilities.size(), 4u);
  SemOptions bad = SemOptions::Ptv3Compact();
  bad.ptv3.patch_sizes = {128, 128};
  EXPECT_THROW(SymmetryEncoder{bad}, Error);
  EXPECT_EQ(SemArchitectureFromName("ptv3"), SemArchitecture::kPtv3);
  EXPECT_THROW(SemArchitectureFromName("pointnet"), Error);
}

TEST_F(SemPtv3Test, TinyTrainingLowersTheLossAndTheCheckpointRoundTrips) {
  ScopedTempDir dir;
  SemTrainOptions options;
  options.model = TinyPtv3();
  options.loop.epochs = 10;
  options.loop.batch_size = 5;
  options.loop.learning_rate = 2e-3;
  options.loop.min_learning_rate = 2e-3;
  options.loop.output_dir = dir.path();
  options.augment = false;
  const std::vector<SemExample> examples = MakeSemExamples(MixedSymmetryModels(), 256, 1);
  const SemTrainResult result = TrainSem(examples, examples, options);
  ASSERT_EQ(result.history.size(), 10u);
  EXPECT_LT(result.history.back().train_loss, 0.7 * result.history.front().train_loss);
  EXPECT_EQ(result.validation.count, 10);

  const SymmetryEncoder loaded = SymmetryEncoder::Load(dir.File("sem.ckpt"));
  EXPECT_EQ(loaded.options().architecture, SemArchitecture::kPtv3);
  EXPECT_EQ(loaded.options().ptv3.channels, options.model.ptv3.channels);
  EXPECT_EQ(loaded.options().ptv3.patch_sizes, options.model.ptv3.patch_sizes);
  EXPECT_EQ(loaded.options().ptv3.orders, options.model.ptv3.orders);
  EXPECT_DOUBLE_EQ(loaded.options().ptv3.grid_size, options.model.ptv3.grid_size);
  EXPECT_EQ(loaded.Fingerprint(), result.encoder.Fingerprint());
  const std::vector<float> a = result.encoder.Embed(examples[0].cad_points);
  const std::vector<float> b = loaded.Embed(examples[0].cad_points);
  ASSERT_EQ(a.size(), 32u);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-6);

  // The embedding cache works the same way on PTv3 weights.
  const EmbeddingCache cache =
      BuildSemEmbeddingCache(loaded, MixedSymmetryModels(), dir.File("cache.bin"));
  EXPECT_EQ(cache.size(), 10u);
  EXPECT_EQ(cache.tag(), "sem:" + loaded.Fingerprint());
  EXPECT_EQ(EmbeddingCache::Load(dir.File("cache.bin")).entries(), cache.entries());

  // Resuming with other architecture options is refused (options are checked by name).
  options.model.ptv3.channels = {8, 24};
  options.loop.epochs = 11;
  EXPECT_THROW(TrainSem(examples, examples, options), Error);
}

TEST_F(SemPtv3Test, StandInFilesLoadAsTheStandIn) {
  ScopedTempDir dir;
  const SymmetryEncoder standin(SemOptions::Tiny(), 3);
  standin.Save(dir.File("standin.pt"));
  const SymmetryEncoder loaded = SymmetryEncoder::Load(dir.File("standin.pt"));
  EXPECT_EQ(loaded.options().architecture, SemArchitecture::kTransformer);
  EXPECT_EQ(loaded.Fingerprint(), standin.Fingerprint());
  // The shipped SEM (written before PTv3 existed) loads unchanged as the stand-in.
  const std::string shipped = JoinPaths(CAOA_SOURCE_DIR, "models/caoa/sem.pt");
  if (!FileExists(shipped)) GTEST_SKIP() << "no " << shipped;
  const SymmetryEncoder sem = SymmetryEncoder::Load(shipped);
  EXPECT_EQ(sem.options().architecture, SemArchitecture::kTransformer);
  EXPECT_EQ(sem.options().embedding_dim, 128);
}

}  // namespace
}  // namespace caoa
