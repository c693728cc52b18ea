#include "caoa/sim/world.h"

#include <gtest/gtest.h>

#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/io/ply.h"
#include "caoa/io/scannet.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

WorldOptions TinyWorld(const std::string& dir) {
  WorldOptions options = NamedWorld("tiny", dir);
  options.num_scenes = 2;
  options.scan.num_frames = 24;
  return options;
}

TEST(World, GeneratesFilesThatReadBackAndScorePerfectly) {
  ScopedTempDir dir;
  const WorldOptions options = TinyWorld(dir.path());
  const std::vector<SceneSummary> summaries = GenerateWorld(options);
  ASSERT_EQ(summaries.size(), 2u);
  ASSERT_EQ(FinalizeWorld(dir.path()), 2);
  const std::vector<ScanAnnotation> annotations =
      ReadFullAnnotations(dir.File("scan2cad/full_annotations.json"));
  const CadAppearances appearances = ReadCadAppearances(dir.File("scan2cad/cad_appearances.json"));
  std::map<std::string, std::vector<PredictionRow>> predictions;
  int instances_resolved = 0, with_id = 0;
  for (const ScanAnnotation& annotation : annotations) {
    const ScanNetScene scene = ReadScanNetScene(dir.File("scans/" + annotation.id_scan));
    EXPECT_GT(scene.mesh.NumVertices(), 1000u);
    ASSERT_TRUE(scene.meta.axis_alignment.has_value());
    EXPECT_FALSE(annotation.aligned_models.empty());
    // The S2C-Completion instance ids resolve to instances with matching labels.
    const ScanAnnotation s2c = ReadS2cScene(
        dir.File("s2c_completion/per_scene/s2c_v2_completion_" + annotation.id_scan + ".json"));
    for (const AlignedModel& model : s2c.aligned_models) {
      if (model.scannet_instance_id < 0) continue;
      ++with_id;
      const ScanInstance* instance = scene.instances.FindByNostuffIndex(model.scannet_instance_id);
      ASSERT_NE(instance, nullptr);
      instances_resolved += LabelAgreesWithSynset(instance->label, model.catid_cad);
    }
    predictions[annotation.id_scan] = GroundTruthAsPredictions(annotation);
  }
  EXPECT_GT(with_id, 0);
  EXPECT_EQ(instances_resolved, with_id);
  const BenchmarkResult result = EvaluateBenchmark(annotations, appearances, predictions);
  EXPECT_EQ(result.Aligned(), result.Total());
  EXPECT_GT(result.Total(), 0);
  // The CAD library is on disk in the ShapeNet layout.
  const auto library = ListCadLibrary(dir.File("shapenet"));
  EXPECT_FALSE(library.empty());
  for (const ScanAnnotation& annotation : annotations) {
    for (const AlignedModel& model : annotation.aligned_models) {
      EXPECT_TRUE(FileExists(dir.File("shapenet/" + model.catid_cad + "/" + model.id_cad +
                                      "/models/model_normalized.obj")));
    }
  }
}

TEST(World, SameSeedSameBytesWhateverTheSharding) {
  ScopedTempDir whole, sharded;
  WorldOptions a = TinyWorld(whole.path());
  GenerateWorld(a);
  for (int shard = 0; shard < 2; ++shard) {
    WorldOptions b = TinyWorld(sharded.path());
    b.shard = ParseShard(std::to_string(shard) + "/2");
    GenerateWorld(b);
  }
  for (const char* scene : {"scene9000_00", "scene9001_00"}) {
    for (const std::string suffix : {"_vh_clean_2.ply", ".aggregation.json",
                                      "_vh_clean_2.0.010000.segs.json", ".txt"}) {
      const std::string path = std::string("scans/") + scene + "/" + scene + suffix;
      EXPECT_EQ(ReadFileToString(whole.File(path)), ReadFileToString(sharded.File(path))) << path;
    }
  }
}

TEST(World, ResumeKeepsFinishedScenes) {
  ScopedTempDir dir;
  WorldOptions options = TinyWorld(dir.path());
  options.num_scenes = 1;
  GenerateWorld(options);
  const std::string ply = dir.File("scans/scene9000_00/scene9000_00_vh_clean_2.ply");
  WriteFileAtomic(ply, "marker");  // A resumed run must not regenerate a finished scene.
  options.num_scenes = 2;
  options.resume = true;
  GenerateWorld(options);
  EXPECT_EQ(ReadFileToString(ply), "marker");
  EXPECT_TRUE(FileExists(dir.File("scans/scene9001_00/scene9001_00_vh_clean_2.ply")));
}

TEST(World, NamedWorldsAndBadOptions) {
  EXPECT_EQ(NamedWorld("train", "x").num_scenes, 150);
  EXPECT_EQ(NamedWorld("val", "x").first_scene_index, 1000);
  EXPECT_THROW(NamedWorld("huge", "x"), InputError);
  WorldOptions bad = NamedWorld("tiny", "");
  EXPECT_THROW(bad.Check(), InputError);
  bad.out_dir = "x";
  bad.cad_split = "dev";
  EXPECT_THROW(bad.Check(), InputError);
}

}  // namespace
}  // namespace caoa
