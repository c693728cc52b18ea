// End-to-end tests of the `caoa` binary: exit codes and messages as a user sees them.
#include <gtest/gtest.h>

#include <array>
#include <map>
#include <cstdio>
#include <memory>

#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/exe/align_command.h"
#include "caoa/io/json.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/segmenter_masks.h"
#include "caoa/pipeline/shipped_models.h"
#include "caoa/pipeline/viewer_script.h"
#include "caoa/sim/world.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

using RunResult = CommandResult;

RunResult RunCaoa(const std::string& arguments) {
  return RunShellCommand(std::string(CAOA_BINARY) + " " + arguments);
}

TEST(Caoa, HelpAndUnknownCommand) {
  const RunResult help = RunCaoa("help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("eval"), std::string::npos);
  const RunResult unknown = RunCaoa("frobnicate");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("unknown command"), std::string::npos);
  EXPECT_EQ(RunCaoa("eval").exit_code, 2);  // Missing required options.
}

TEST(Caoa, VersionReportsOpenBlas) {
  const RunResult version = RunCaoa("version");
  EXPECT_EQ(version.exit_code, 0) << version.output;
  EXPECT_NE(version.output.find("OpenBLAS"), std::string::npos);
}

class EvalCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    ScanAnnotation scan;
    scan.id_scan = "scene0005_00";
    scan.world_from_scan = Pose9::FromWxyz(Eigen::Vector3d(1, 0, 0), {M_SQRT1_2, -M_SQRT1_2, 0, 0},
                                           Eigen::Vector3d::Ones());
    for (int i = 0; i < 3; ++i) {
      AlignedModel model;
      model.catid_cad = i == 2 ? "04379243" : "03001627";
      model.id_cad = "model" + std::to_string(i);
      model.world_from_cad =
          Pose9::FromWxyz(Eigen::Vector3d(i, 0, -i), {1, 0, 0, 0}, Eigen::Vector3d(0.5, 0.8, 0.5));
      model.center = Eigen::Vector3d(0, 0.1, 0);
      scan.aligned_models.push_back(model);
    }
    annotations_ = dir_.File("full_annotations.json");
    appearances_ = dir_.File("cad_appearances.json");
    WriteFullAnnotations(annotations_, {scan});
    WriteCadAppearances(appearances_, AppearancesFromAnnotations({scan}));
    CreateDirectories(dir_.File("pred"));
    WritePredictionCsv(dir_.File("pred/scene0005_00.csv"), GroundTruthAsPredictions(scan));
  }
  std::string Args() const {
    return "eval --annotations " + annotations_ + " --appearances " + appearances_ +
           " --predictions " + dir_.File("pred");
  }
  ScopedTempDir dir_;
  std::string annotations_, appearances_;
};

TEST_F(EvalCommand, GroundTruthScoresFullMarksAndWritesJson) {
  const RunResult run = RunCaoa(Args() + " --output-json " + dir_.File("result.json"));
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("3/3 aligned"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("100.00 | 100.00 |"), std::string::npos) << run.output;
  EXPECT_TRUE(FileExists(dir_.File("result.json")));
}

TEST_F(EvalCommand, MalformedCsvNamesTheFile) {
  WriteTestFile(dir_.File("pred/scene0005_00.csv"), "header\n03001627,model0,1,2\n");
  const RunResult run = RunCaoa(Args() + " --output-json " + dir_.File("result.json"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("scene0005_00.csv"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("12 columns"), std::string::npos) << run.output;
  EXPECT_FALSE(FileExists(dir_.File("result.json")));  // Nothing half-written.
}

TEST_F(EvalCommand, InvalidJsonAnnotations) {
  WriteTestFile(annotations_, "[{\"id_scan\": ");
  const RunResult run = RunCaoa(Args());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("invalid JSON"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace caoa

namespace caoa {
namespace {

// The real S2C-Completion annotation of two scans, written as predictions by `caoa gt-to-csv`,
// scores 100% through `caoa eval` (appearances derived from the annotation).
TEST(Caoa, RealGroundTruthThroughCsvScoresFullMarks) {
  CAOA_REQUIRE_REAL_DATA();
  ScopedTempDir dir;
  const std::string annotations = RealDataDir() + "/s2c_completion/per_scene";
  const RunResult export_run = RunCaoa("gt-to-csv --annotations " + annotations + " --out " +
                                       dir.File("pred") + " --scans scene0000_00,scene0430_00");
  ASSERT_EQ(export_run.exit_code, 0) << export_run.output;
  const RunResult eval =
      RunCaoa("eval --annotations " + annotations + " --predictions " + dir.File("pred"));
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_NE(eval.output.find("2 scans, 52/52 aligned"), std::string::npos) << eval.output;
}

}  // namespace
}  // namespace caoa

namespace caoa {
namespace {

// `caoa demo`, the README's main command, with the committed weights: simulates a room, aligns
// it, scores it and names the picture.
TEST(Caoa, DemoAlignsASimulatedSceneWithTheShippedWeights) {
  ScopedTempDir dir;
  const RunResult demo = RunCaoa("demo --objects 6 --threads 2 --work " + dir.File("demo"));
  ASSERT_EQ(demo.exit_code, 0) << demo.output;
  EXPECT_NE(demo.output.find("annotated objects aligned"), std::string::npos) << demo.output;
  EXPECT_NE(demo.output.find("| chair |"), std::string::npos) << demo.output;
  const std::string picture = dir.File("demo/align/scans/scene9500_00/render.png");
  EXPECT_TRUE(FileExists(picture)) << demo.output;
  EXPECT_TRUE(FileExists(dir.File("demo/benchmark.json")));
  // The viewer page's path next to the PNG's (docs/viewer.md), when this build has its script.
  if (*ViewerScriptText() != '\0') {
    const std::string page = dir.File("demo/align/view/scene9500_00.html");
    EXPECT_NE(demo.output.find("viewer: " + page), std::string::npos) << demo.output;
    EXPECT_TRUE(FileExists(page));
  } else {
    EXPECT_NE(demo.output.find("viewer: not written"), std::string::npos) << demo.output;
  }
  // A second run reuses the cached scene.
  const RunResult again = RunCaoa("demo --objects 6 --threads 2 --work " + dir.File("demo"));
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("scene reused"), std::string::npos) << again.output;
}

// The shipped segmenter's masks: each instance's class first, then up to two runners-up that
// reach the ratio of its probability; a ratio above 1 keeps the class alone.
TEST(Caoa, SegmenterMasksOfferRunnerUpCategories) {
  ScopedTempDir dir;
  WorldOptions world = NamedWorld("tiny", dir.File("world"));
  world.num_scenes = 1;
  world.scan.num_frames = 24;
  world.room.fixed_object_count = 8;
  GenerateWorld(world);
  const std::vector<std::string> scans = ListScanFolders(dir.File("world/scans"));
  ASSERT_EQ(scans.size(), 1u);
  const ScanNetScene scene = ReadScanNetScene(scans[0]);
  const ScanObjects single = LoadSegmenterMasks(DefaultSegmenterPath(), 2.0)(scene);
  const ScanObjects some = LoadSegmenterMasks(DefaultSegmenterPath(), 0.3)(scene);
  const ScanObjects many = LoadSegmenterMasks(DefaultSegmenterPath(), 1e-6)(scene);
  ASSERT_FALSE(single.objects.empty());
  ASSERT_EQ(single.objects.size(), some.objects.size());
  ASSERT_EQ(single.objects.size(), many.objects.size());
  size_t runners_up = 0;
  for (size_t i = 0; i < single.objects.size(); ++i) {
    EXPECT_EQ(single.objects[i].vertices, many.objects[i].vertices);
    ASSERT_EQ(single.objects[i].candidate_synsets.size(), 1u);
    EXPECT_EQ(some.objects[i].candidate_synsets.front(), single.objects[i].candidate_synsets[0]);
    EXPECT_LE(some.objects[i].candidate_synsets.size(), many.objects[i].candidate_synsets.size());
    EXPECT_LE(many.objects[i].candidate_synsets.size(), 3u);
    runners_up += many.objects[i].candidate_synsets.size() - 1;
  }
  EXPECT_GT(runners_up, 0u);
  EXPECT_THROW(LoadSegmenterMasks(DefaultSegmenterPath(), 0.0), InputError);

  // `caoa eval-segmenter` scores the world; a world without annotations is named.
  const RunResult scored = RunCaoa("eval-segmenter --world " + dir.File("world") +
                                   " --output-json " + dir.File("segmentation.json"));
  ASSERT_EQ(scored.exit_code, 0) << scored.output;
  EXPECT_NE(scored.output.find("most frequent errors"), std::string::npos) << scored.output;
  const Json metrics = ReadJsonFile(dir.File("segmentation.json"));
  EXPECT_EQ(metrics["scenes"].get<int>(), 1);
  EXPECT_GT(metrics["truth_instances"].get<int>(), 0);
  EXPECT_TRUE(metrics.contains("confusion"));
  const RunResult missing = RunCaoa("eval-segmenter --world " + dir.File("no_world"));
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("no_world"), std::string::npos) << missing.output;
}

TEST(Caoa, AlignRefusesBadInputsWithTheirNames) {
  ScopedTempDir dir;
  const RunResult no_library = RunCaoa("align --scans " + dir.path() + " --library " +
                                       dir.File("nope") + " --out " + dir.File("out"));
  EXPECT_EQ(no_library.exit_code, 2) << no_library.output;
  EXPECT_NE(no_library.output.find("no scan folders"), std::string::npos) << no_library.output;
  WriteTestFile(dir.File("room.ply"), "ply\nformat ascii 1.0\nelement vertex 2\n");
  const RunResult missing_models =
      RunCaoa("align --scans " + dir.File("room.ply") + " --library " + dir.path() + " --models " +
              dir.File("models") + " --out " + dir.File("out"));
  EXPECT_EQ(missing_models.exit_code, 2) << missing_models.output;
  EXPECT_NE(missing_models.output.find(dir.File("models")), std::string::npos)
      << missing_models.output;
  const RunResult bad_method = RunCaoa("align --scans " + dir.File("room.ply") + " --library " +
                                       dir.path() + " --out " + dir.File("out") + " --method icp");
  EXPECT_EQ(bad_method.exit_code, 2) << bad_method.output;
  EXPECT_NE(bad_method.output.find("unknown method 'icp'"), std::string::npos) << bad_method.output;
  const RunResult bad_limit =
      RunCaoa("align --scans " + dir.File("room.ply") + " --library " + dir.path() + " --out " +
              dir.File("out") + " --max-scan-vertices 0");
  EXPECT_EQ(bad_limit.exit_code, 2) << bad_limit.output;
  EXPECT_NE(bad_limit.output.find("--max-scan-vertices"), std::string::npos) << bad_limit.output;
}

TEST(Caoa, SimulateTwinRefusesBadInputsWithTheirNames) {
  ScopedTempDir dir;
  CreateDirectories(dir.File("s2c"));
  const std::string twin = "simulate --world twin --out " + dir.File("out");
  const RunResult no_library =
      RunCaoa(twin + " --library " + dir.File("nope") + " --s2c " + dir.File("s2c"));
  EXPECT_EQ(no_library.exit_code, 2) << no_library.output;
  EXPECT_NE(no_library.output.find(dir.File("nope")), std::string::npos) << no_library.output;
  const RunResult bad_split =
      RunCaoa(twin + " --library " + dir.path() + " --s2c " + dir.File("s2c") + " --split test");
  EXPECT_EQ(bad_split.exit_code, 2) << bad_split.output;
  EXPECT_NE(bad_split.output.find("--split"), std::string::npos) << bad_split.output;
  const RunResult unknown_scan = RunCaoa(twin + " --library " + dir.path() + " --s2c " +
                                         dir.File("s2c") + " --scans scene0001_00");
  EXPECT_EQ(unknown_scan.exit_code, 2) << unknown_scan.output;
  EXPECT_NE(unknown_scan.output.find("s2c_v2_completion_scene0001_00.json"), std::string::npos)
      << unknown_scan.output;
}

// Every documented ablation flag of `caoa align`, alone and combined, runs with the shipped
// weights of a fresh checkout (models/caoa) on the demo world.
TEST(Caoa, AlignRunsEveryAblationFlagWithTheShippedWeights) {
  ScopedTempDir dir;
  const RunResult demo = RunCaoa("demo --work " + dir.path() + " --threads 2");
  ASSERT_EQ(demo.exit_code, 0) << demo.output;
  const std::string world = dir.File("world_seed7_10");
  int runs = 0;
  const auto align = [&](const std::string& flags) {
    const std::string out = dir.File("align_" + std::to_string(runs++));
    const RunResult run =
        RunCaoa("align --scans " + world + "/scans --library " + world + "/shapenet " +
                "--cad-appearances " + world + "/scan2cad/cad_appearances.json --no-render " +
                "--quiet --threads 2 --out " + out + " " + flags);
    EXPECT_EQ(run.exit_code, 0) << flags << "\n" << run.output;
    const std::string csv = out + "/predictions/scene9500_00.csv";
    EXPECT_TRUE(FileExists(csv)) << flags;
    if (!FileExists(csv)) return std::string();
    EXPECT_GE(ReadPredictionCsv(csv).size(), 5u) << flags;  // Of the room's 10 objects.
    return ReadFileToString(csv, 1 << 20);
  };
  const std::string full = align("");
  std::map<std::string, std::string> csv_of;
  for (const std::string flags :
       {"--no-completion", "--no-context", "--no-sem", "--no-completion --no-sem",
        "--no-context --no-sem", "--no-completion --no-context",
        "--no-completion --no-context --no-sem"}) {
    csv_of[flags] = align(flags);
    // Each combination runs other weights than the full configuration.
    EXPECT_NE(csv_of[flags], full) << flags;
  }
  // Without completion CAPCM is not run, so its context does not matter.
  EXPECT_EQ(csv_of["--no-completion --no-context"], csv_of["--no-completion"]);
  EXPECT_EQ(csv_of["--no-completion --no-context --no-sem"], csv_of["--no-completion --no-sem"]);
}

// The help of align and segment shows every option's default, flags none.
TEST(Caoa, AlignAndSegmentHelpShowEveryDefault) {
  const RunResult align = RunCaoa("align --help");
  EXPECT_EQ(align.exit_code, 0) << align.output;
  for (const char* shown : {"--min-confidence FLOAT=0", "--fit-candidates INT=3",
                            "--context-radius FLOAT=1", "--min-points INT=30", "--masks TEXT=gt",
                            "--method TEXT=caoa", "--runner-up-ratio FLOAT=0.3",
                            "--max-scan-vertices UINT=3000000", "--shard TEXT=0/1"}) {
    EXPECT_NE(align.output.find(shown), std::string::npos) << shown << "\n" << align.output;
  }
  const RunResult segment = RunCaoa("segment --help");
  EXPECT_EQ(segment.exit_code, 0) << segment.output;
  EXPECT_NE(segment.output.find("--shard TEXT=0/1"), std::string::npos) << segment.output;
  for (const RunResult* help : {&align, &segment}) {
    EXPECT_EQ(help->output.find("{false}"), std::string::npos) << help->output;
    EXPECT_EQ(help->output.find("=false"), std::string::npos) << help->output;
    EXPECT_NE(help->output.find("--resume "), std::string::npos) << help->output;
  }
}

}  // namespace
}  // namespace caoa
