#include "caoa/sim/synthetic_builder.h"

#include <gtest/gtest.h>

#include <string>

#include "caoa/dataset/storage.h"
#include "caoa/io/cad_library.h"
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

}  // namespace
}  // namespace caoa
