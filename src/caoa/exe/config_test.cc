// --config FILE and --print-config, which ParseCommandOptions gives every command: the printed
// options read back give the same options and the same result; a bad config file is an error
// (exit 2) naming it.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/exe/cli_in_process_test.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/io/scan2cad.h"
#include "caoa/testing/testing.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

// `caoa <arguments>` in this process (no LibTorch start-up per run); stdout, then stderr.
CommandResult RunCaoaHere(const std::string& arguments) {
  testing::internal::CaptureStderr();
  CommandResult result = RunCaoaInProcess(arguments);
  result.output += testing::internal::GetCapturedStderr();
  return result;
}

// One annotated scan with its ground truth as predictions: `caoa eval` scores it in milliseconds.
class ConfigFile : public ::testing::Test {
 protected:
  void SetUp() override {
    ScanAnnotation scan;
    scan.id_scan = "scene0007_00";
    for (int i = 0; i < 2; ++i) {
      AlignedModel model;
      model.catid_cad = "03001627";
      model.id_cad = "chair" + std::to_string(i);
      model.world_from_cad =
          Pose9::FromWxyz(Eigen::Vector3d(i, 1, 0), {1, 0, 0, 0}, Eigen::Vector3d(0.5, 0.9, 0.5));
      scan.aligned_models.push_back(model);
    }
    WriteFullAnnotations(dir_.File("full_annotations.json"), {scan});
    WriteCadAppearances(dir_.File("cad_appearances.json"), AppearancesFromAnnotations({scan}));
    CreateDirectories(dir_.File("pred"));
    std::vector<PredictionRow> rows = GroundTruthAsPredictions(scan);
    rows.pop_back();  // One of two aligned: a result that is not trivially all or nothing.
    WritePredictionCsv(dir_.File("pred/scene0007_00.csv"), rows);
  }
  std::string EvalArgs() const {
    return "eval --annotations " + dir_.File("full_annotations.json") + " --appearances " +
           dir_.File("cad_appearances.json") + " --predictions " + dir_.File("pred");
  }
  ScopedTempDir dir_;
};

TEST_F(ConfigFile, EvalPrintConfigRoundTripGivesTheSameOptionsAndResult) {
  const CommandResult printed =
      RunCaoaInProcess(EvalArgs() + " --output-json " + dir_.File("a.json") + " --print-config");
  ASSERT_EQ(printed.exit_code, 0);
  EXPECT_TRUE(Contains(printed.output, "annotations=\"" + dir_.File("full_annotations.json")))
      << printed.output;
  EXPECT_TRUE(Contains(printed.output, "strict=false")) << printed.output;  // A default.
  EXPECT_FALSE(Contains(printed.output, "print-config")) << printed.output;
  EXPECT_FALSE(FileExists(dir_.File("a.json")));  // Printed, not run.
  WriteTestFile(dir_.File("run.toml"), printed.output);

  const CommandResult again =
      RunCaoaInProcess("eval --config " + dir_.File("run.toml") + " --print-config");
  ASSERT_EQ(again.exit_code, 0);
  EXPECT_EQ(again.output, printed.output);

  const CommandResult direct =
      RunCaoaHere(EvalArgs() + " --output-json " + dir_.File("direct.json"));
  ASSERT_EQ(direct.exit_code, 0) << direct.output;
  EXPECT_TRUE(Contains(direct.output, "1/2 aligned")) << direct.output;
  // The command line overrides the file (here: where the JSON goes).
  const CommandResult from_file = RunCaoaHere("eval --config " + dir_.File("run.toml") +
                                              " --output-json " + dir_.File("from_file.json"));
  ASSERT_EQ(from_file.exit_code, 0) << from_file.output;
  std::string output = from_file.output;  // The same but for the JSON's path in "wrote ...".
  const std::string path = dir_.File("from_file.json");
  output.replace(output.find(path), path.size(), dir_.File("direct.json"));
  EXPECT_EQ(output, direct.output);
  EXPECT_EQ(ReadFileToString(dir_.File("from_file.json")),
            ReadFileToString(dir_.File("direct.json")));
  EXPECT_FALSE(FileExists(dir_.File("a.json")));
}

TEST_F(ConfigFile, AlignPrintConfigRoundTrip) {
  const std::string args = "align --scans " + dir_.File("scan_a") + " " + dir_.File("scan_b") +
                           " --library " + dir_.File("library") + " --out " + dir_.File("out") +
                           " --no-refine --fit-candidates 2 --masks segmenter --threads 1";
  const CommandResult printed = RunCaoaInProcess(args + " --print-config");
  ASSERT_EQ(printed.exit_code, 0);
  for (const std::string& line :
       {"scans=[\"" + dir_.File("scan_a") + "\", \"" + dir_.File("scan_b") + "\"]",
        std::string("no-refine=true"), std::string("fit-candidates=2"),
        std::string("masks=\"segmenter\""), std::string("no-sem=false"),
        std::string("context-radius=")}) {
    EXPECT_TRUE(Contains(printed.output, line)) << line << " not in\n" << printed.output;
  }
  WriteTestFile(dir_.File("align.toml"), printed.output);
  const CommandResult again =
      RunCaoaInProcess("align --config " + dir_.File("align.toml") + " --print-config");
  ASSERT_EQ(again.exit_code, 0);
  EXPECT_EQ(again.output, printed.output);
  // A command-line option on top of the file changes just that option.
  const CommandResult changed = RunCaoaInProcess("align --config " + dir_.File("align.toml") +
                                                 " --fit-candidates 3 --print-config");
  ASSERT_EQ(changed.exit_code, 0);
  EXPECT_TRUE(Contains(changed.output, "fit-candidates=3"));
  EXPECT_TRUE(Contains(changed.output, "no-refine=true"));
}

// The same result: `caoa align` on a one-room simulated world, run from the command line and from
// the file its --print-config wrote (with --out moved on the command line), writes the same CSV.
TEST_F(ConfigFile, AlignFromPrintedConfigGivesTheSameResult) {
  const std::string world = dir_.File("world");
  const CommandResult simulated =
      RunCaoaHere("simulate --out " + world + " --world tiny --scenes 1 --pictures 0");
  ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
  const std::string args = "align --scans " + world + "/scans --library " + world +
                           "/shapenet --no-render --quiet --threads 2 --no-refine "
                           "--fit-candidates 2 --min-points 50 --out ";
  const CommandResult direct = RunCaoaHere(args + dir_.File("direct"));
  ASSERT_EQ(direct.exit_code, 0) << direct.output;
  const CommandResult printed = RunCaoaInProcess(args + dir_.File("direct") + " --print-config");
  ASSERT_EQ(printed.exit_code, 0);
  WriteTestFile(dir_.File("align.toml"), printed.output);
  const CommandResult from_file =
      RunCaoaHere("align --config " + dir_.File("align.toml") + " --out " + dir_.File("from_file"));
  ASSERT_EQ(from_file.exit_code, 0) << from_file.output;
  const std::vector<std::string> csvs = ListFiles(dir_.File("direct/predictions"), ".csv");
  ASSERT_EQ(csvs.size(), 1u);
  const std::string csv = ReadFileToString(csvs.front());
  EXPECT_GE(std::count(csv.begin(), csv.end(), '\n'), 2) << csv;  // Some objects aligned.
  EXPECT_EQ(ReadFileToString(dir_.File("from_file/predictions/" + Basename(csvs.front()))), csv);
}

TEST_F(ConfigFile, MalformedConfigIsAnErrorNamingTheFile) {
  const std::string bad = dir_.File("bad.toml");
  struct Case {
    std::string contents, expected;
  };
  const std::vector<Case> cases = {
      {"annotations = \"x.json\"\nno-such-option = 3\n", "'no-such-option' is not an option"},
      {"strict = maybe\n", "strict"},
      {"[section\npredictions = 3\n", ""},
  };
  for (const Case& test : cases) {
    WriteTestFile(bad, test.contents);
    const CommandResult run = RunCaoaHere(EvalArgs() + " --config " + bad);
    EXPECT_EQ(run.exit_code, 2) << test.contents << run.output;
    EXPECT_TRUE(Contains(run.output, bad)) << test.contents << run.output;
    EXPECT_TRUE(Contains(run.output, test.expected)) << test.contents << run.output;
  }
  const CommandResult missing = RunCaoaHere(EvalArgs() + " --config " + dir_.File("none.toml"));
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_TRUE(Contains(missing.output, dir_.File("none.toml"))) << missing.output;
}

// Every command, and every kind of the grouped ones, takes --config and --print-config.
TEST(ConfigOptions, EveryCommandTakesThem) {
  std::vector<std::string> commands;
  for (const Command& command : AllCommands()) {
    if (command.name == "help" || command.name == "dataset" || command.name == "train" ||
        command.name == "library") {
      continue;
    }
    commands.push_back(command.name);
  }
  for (const char* kind : {"s2c", "sn-indoor", "pcn", "shapenet55", "shapenet34", "view"}) {
    commands.push_back(std::string("dataset ") + kind);
  }
  for (const char* kind : {"capcm", "sem", "ocam", "retrieval", "segmenter"}) {
    commands.push_back(std::string("train ") + kind);
  }
  for (const char* kind : {"import-vox", "mesh-error", "label"}) {
    commands.push_back(std::string("library ") + kind);
  }
  for (const std::string& command : commands) {
    const CommandResult help = RunCaoaInProcess(command + " --help");
    EXPECT_EQ(help.exit_code, 0) << command;
    EXPECT_TRUE(Contains(help.output, "--config")) << command << ":\n" << help.output;
    EXPECT_TRUE(Contains(help.output, "--print-config")) << command << ":\n" << help.output;
  }
}

}  // namespace
}  // namespace caoa
