#include "caoa/sim/synthetic_builder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "caoa/dataset/storage.h"
#include "caoa/io/cad_library.h"
#include "caoa/io/json.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

TEST(SyntheticBuilder, BuildsOneShardAndKeepsItOnResume) {
  ScopedTempDir dir;
  const std::string library = dir.File("library");
  WriteCadLibrary(library, {GenerateCadModel("chair", 1), GenerateCadModel("table", 2),
                            GenerateCadModel("lamp", 3)});
  SyntheticDatasetOptions options;
  options.kind = DatasetKind::kPcn;
  options.cad_root = library;
  options.out_dir = dir.File("out");
  options.name = "pcn";
  options.views = 2;
  options.max_models = 2;
  EXPECT_EQ(BuildSyntheticDataset(options), 4u);  // 2 models x 2 views.
  const std::string manifest = ShardManifestPath(options.out_dir, "pcn", options.shard);
  const DatasetReader reader = DatasetReader::OpenShard(manifest);
  ASSERT_EQ(reader.size(), 4u);
  EXPECT_EQ(reader.Read(0).kind, DatasetKind::kPcn);

  // A complete shard of the same options and seed is kept; another seed rebuilds it.
  options.resume = true;
  EXPECT_EQ(BuildSyntheticDataset(options), 0u);
  options.seed += 1;
  EXPECT_EQ(BuildSyntheticDataset(options), 4u);

  options.cad_root = dir.File("missing");
  EXPECT_THROW(BuildSyntheticDataset(options), InputError);
}

// SN-Indoor on a real library: every real ShapeNet mesh of ../shared/data/real (the six of
// shapenet/ and the 42 of shapenet_extra/, one library of links, no caoa index) and one broken
// model, in two shards. The broken model is skipped with a warning and counted; every other
// model gives its view, on its surface.
TEST(SyntheticBuilder, SnIndoorOnEveryRealShapeNetMeshSkipsTheBrokenOne) {
  CAOA_REQUIRE_REAL_DATA();
  ScopedTempDir dir;
  const std::string library = dir.File("library");
  int real_models = 0;
  for (const char* root : {"shapenet", "shapenet_extra"}) {
    for (const CadLibraryEntry& entry : ListCadLibrary(JoinPaths(RealDataDir(), root))) {
      const std::string folder = JoinPaths(JoinPaths(library, entry.synset), entry.model_id);
      CreateDirectories(JoinPaths(folder, "models"));
      std::filesystem::create_symlink(entry.obj_path,
                                      JoinPaths(folder, "models/model_normalized.obj"));
      ++real_models;
    }
  }
  ASSERT_EQ(real_models, 48);
  CreateDirectories(library + "/03001627/00000000000000000000000000000bad/models");
  WriteTestFile(library + "/03001627/00000000000000000000000000000bad/models/model_normalized.obj",
                "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  std::map<std::string, CadModel> models;
  for (const CadLibraryEntry& entry : ListCadLibrary(library)) {
    CadModel model;
    std::string reason;
    if (TryLoadCadModel(entry, &model, &reason)) models[entry.Key()] = model;
  }
  ASSERT_EQ(models.size(), 48u);

  SyntheticDatasetOptions options;
  options.kind = DatasetKind::kSnIndoor;
  options.cad_root = library;
  options.out_dir = dir.File("out");
  options.name = "snindoor";
  options.views = 1;
  size_t samples = 0;
  for (int i = 0; i < 2; ++i) {
    options.shard = Shard{i, 2};
    samples += BuildSyntheticDataset(options);
  }
  EXPECT_EQ(samples, 48u);
  const DatasetReader reader = DatasetReader::Open(options.out_dir, "snindoor");
  ASSERT_EQ(reader.size(), 48u);
  int unreadable = 0;
  for (const ShardInfo& shard : reader.shards()) {
    unreadable += ParseJsonText(shard.report_json, "report")["unreadable_models"].get<int>();
  }
  EXPECT_EQ(unreadable, 1);
  for (size_t i = 0; i < reader.size(); ++i) {
    const CompletionSample sample = reader.Read(i);
    const CadModel& model = models.at(sample.catid_cad + "_" + sample.id_cad);
    ASSERT_EQ(sample.object.size(), 2048u) << sample.sample_id;
    // Model frame, unit diagonal: the partial lies in the model's box up to the sensor noise.
    const Aabb box = Aabb::FromPoints(model.mesh.vertices);
    const Aabb partial = Aabb::FromPoints(sample.object);
    EXPECT_NEAR(box.Extent().norm(), 1.0, 1e-3) << sample.sample_id;
    EXPECT_TRUE((partial.min.array() >= box.min.array() - 0.03f).all() &&
                (partial.max.array() <= box.max.array() + 0.03f).all())
        << sample.sample_id;
  }
}

}  // namespace
}  // namespace caoa
