#include "caoa/sim/world.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/io/ply.h"
#include "caoa/io/scannet.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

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

// A run without --resume that rewrites a finished scene with other options and is killed
// part-way: the old scene's marker (its S2C-Completion file, written last) must not vouch for the
// new files, or --resume would keep a scene mixed from two runs. The worlds are generated in
// child processes (the parent is killed nothing and forks before any generation of its own).
// The one-scene world KilledRewriteIsNotKeptByResume generates, kills and resumes.
WorldOptions OneSceneWorld(const std::string& out, int seed, bool resume) {
  WorldOptions options = TinyWorld(out);
  options.num_scenes = 1;
  options.seed = seed;
  options.write_library = false;
  options.resume = resume;
  return options;
}

constexpr char kChildWorldVariable[] = "CAOA_WORLD_TEST_CHILD";  // "<out>|<seed>|<resume 0/1>".

// The child process of KilledRewriteIsNotKeptByResume: this test binary started again (fork +
// exec) with kChildWorldVariable set. A forked copy of a process whose OpenMP / Open3D thread
// pools earlier tests have started can hang in them, a fresh process cannot.
TEST(World, ChildProcessOfTheKillTest) {
  const char* spec = std::getenv(kChildWorldVariable);
  if (spec == nullptr) GTEST_SKIP() << "runs only as the child of KilledRewriteIsNotKeptByResume";
  const std::vector<std::string> fields = Split(spec, '|');
  ASSERT_EQ(fields.size(), 3u) << spec;
  GenerateWorld(OneSceneWorld(fields[0], std::stoi(fields[1]), fields[2] == "1"));
}

pid_t GenerateWorldInAChild(const std::string& out, int seed, bool resume = false) {
  // Everything the child needs is built before fork(): between fork and exec only
  // async-signal-safe calls (execve, _exit), no allocation.
  const std::string variable = std::string(kChildWorldVariable) + "=" + out + "|" +
                               std::to_string(seed) + "|" + (resume ? "1" : "0");
  std::vector<char*> environment;
  for (char** entry = environ; *entry != nullptr; ++entry) environment.push_back(*entry);
  environment.push_back(const_cast<char*>(variable.c_str()));
  environment.push_back(nullptr);
  char name[] = "world_test_child";
  char filter[] = "--gtest_filter=World.ChildProcessOfTheKillTest";
  char* const arguments[] = {name, filter, nullptr};
  const pid_t pid = fork();
  if (pid == 0) {
    execve("/proc/self/exe", arguments, environment.data());
    _exit(127);  // exec failed.
  }
  return pid;
}

TEST(World, KilledRewriteIsNotKeptByResume) {
  ScopedTempDir dir, fresh;
  const std::string scene = "scene9000_00";
  const std::string mesh = dir.File("scans/" + scene + "/" + scene + "_vh_clean_2.ply");
  const std::string marker = dir.File("s2c_completion/per_scene/s2c_v2_completion_" + scene +
                                      ".json");
  int status = 0;
  const pid_t first = GenerateWorldInAChild(dir.path(), 11);
  ASSERT_EQ(waitpid(first, &status, 0), first);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  ASSERT_TRUE(FileExists(marker));
  struct stat before;
  ASSERT_EQ(stat(mesh.c_str(), &before), 0);

  // Rewrite with seed 12; kill as soon as the mesh is being replaced or has been.
  const pid_t second = GenerateWorldInAChild(dir.path(), 12);
  bool killed = false;
  for (int polls = 0; polls < 20'000'000; ++polls) {
    if (waitpid(second, &status, WNOHANG) == second) break;
    struct stat now;
    const bool replaced =
        stat(mesh.c_str(), &now) == 0 && (now.st_mtim.tv_sec != before.st_mtim.tv_sec ||
                                          now.st_mtim.tv_nsec != before.st_mtim.tv_nsec);
    bool temporary = false;
    for (const std::string& path : ListFiles(Dirname(mesh))) {
      temporary = temporary || path.find(".ply.tmp.") != std::string::npos;
    }
    if (replaced || temporary) {
      kill(second, SIGKILL);
      waitpid(second, &status, 0);
      killed = WIFSIGNALED(status);
      break;
    }
    usleep(200);
  }
  EXPECT_TRUE(killed) << "the rewrite ended before it was killed";
  // Either no marker, or one written after the mesh it describes.
  struct stat mesh_now, marker_now;
  if (stat(marker.c_str(), &marker_now) == 0 && stat(mesh.c_str(), &mesh_now) == 0) {
    EXPECT_FALSE(std::make_pair(marker_now.st_mtim.tv_sec, marker_now.st_mtim.tv_nsec) <
                 std::make_pair(mesh_now.st_mtim.tv_sec, mesh_now.st_mtim.tv_nsec))
        << "the seed-11 marker vouches for a seed-12 mesh";
  }
  // --resume finishes the seed-12 scene: the same bytes as a fresh seed-12 world.
  const pid_t resumed = GenerateWorldInAChild(dir.path(), 12, /*resume=*/true);
  ASSERT_EQ(waitpid(resumed, &status, 0), resumed);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const pid_t reference = GenerateWorldInAChild(fresh.path(), 12);
  ASSERT_EQ(waitpid(reference, &status, 0), reference);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  for (const std::string suffix : {"_vh_clean_2.ply", ".aggregation.json",
                                    "_vh_clean_2.0.010000.segs.json", ".txt"}) {
    const std::string path = "scans/" + scene + "/" + scene + suffix;
    EXPECT_TRUE(ReadFileToString(dir.File(path)) == ReadFileToString(fresh.File(path))) << path;
  }
  const std::string s2c = "s2c_completion/per_scene/s2c_v2_completion_" + scene + ".json";
  EXPECT_TRUE(ReadFileToString(dir.File(s2c)) == ReadFileToString(fresh.File(s2c)));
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
