// The dataset, training and help commands of the `caoa` binary as a user meets them with messy
// input (issue #17): help texts with their own names and defaults, broken OBJ files in the
// library, splits without test samples, unwritable output folders, empty datasets.
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <regex>
#include <string>
#include <vector>

#include "caoa/exe/cli_in_process_test.h"
#include "caoa/exe/commands.h"
#include "caoa/io/scan2cad.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/testing/testing.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

using RunResult = CommandResult;

RunResult RunCaoa(const std::string& arguments) {
  return RunShellCommand(std::string(CAOA_BINARY) + " " + arguments);
}

// A small simulated library with every model in the train split (so that nothing has test
// samples) and the first model's OBJ overwritten with garbage bytes; an SN-Indoor dataset of it.
class DataCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared_ = new ScopedTempDir();
    CadLibraryOptions options;
    options.seed = 41;
    options.models_per_large_category = 1;
    options.models_per_small_category = 1;
    options.test_fraction = 0.0;
    WriteCadLibrary(Library(), GenerateCadLibrary(options));
    const std::vector<CadLibraryEntry> entries = ListCadLibrary(Library());
    broken_key_ = new std::string(entries.front().Key());
    WriteTestFile(entries.front().obj_path,
                  std::string("\x89PNG\r\n\x1a\n\x1b[2J\xff\xfe garbage", 24));
    const RunResult build = RunCaoa("dataset sn-indoor --cad " + Library() + " --out " +
                                    Datasets() + " --views 1 --max-models 6");
    ASSERT_EQ(build.exit_code, 0) << build.output;
  }
  static void TearDownTestSuite() {
    delete shared_;
    delete broken_key_;
  }
  static std::string Library() { return shared_->File("library"); }
  static std::string Datasets() { return shared_->File("datasets"); }

  // A folder in which no file can be created, even by root (who passes permission checks):
  // /proc/self is a folder that takes no new files.
  std::string UnwritableFolder() {
    if (geteuid() == 0) return "/proc/self";
    const std::string folder = dir_.File("read_only");
    CreateDirectories(folder);
    chmod(folder.c_str(), 0555);
    return folder;
  }

  static ScopedTempDir* shared_;
  static std::string* broken_key_;
  ScopedTempDir dir_;
};

ScopedTempDir* DataCli::shared_ = nullptr;
std::string* DataCli::broken_key_ = nullptr;

// Defaults are shown by CLI11 (ShowDefaults) only: no help text repeats its option's shown default
// in parentheses, as in "--trees INT=64  (64)". Explanations such as "(0 = all cores)" stay.
TEST(DataCliHelp, NoHelpTextRepeatsItsShownDefault) {
  std::vector<std::string> commands;
  for (const Command& command : AllCommands()) {
    if (command.name != "dataset" && command.name != "train" && command.name != "library") {
      commands.push_back(command.name);
    }
  }
  commands.push_back("library label");
  for (const char* kind : {"s2c", "sn-indoor", "pcn", "shapenet55", "shapenet34", "view"}) {
    commands.push_back(std::string("dataset ") + kind);
  }
  for (const char* kind : {"capcm", "sem", "ocam", "retrieval", "segmenter"}) {
    commands.push_back(std::string("train ") + kind);
  }
  // "  --objects INT=10   annotated objects in the room (10)": the shown default, the last
  // parenthesis of the line.
  const std::regex option_line(R"(^\s*--\S+ [A-Z][^=\s]*=(\S+)\s.*\(([^()]*)\)\s*$)");
  int checked = 0;
  for (const std::string& command : commands) {
    const RunResult help = RunCaoaInProcess(command + " --help");
    ASSERT_EQ(help.exit_code, 0) << command << ": " << help.output;
    for (const std::string& line : Split(help.output, '\n')) {
      std::smatch match;
      if (!std::regex_match(line, match, option_line)) continue;
      ++checked;
      EXPECT_NE(match[1].str(), match[2].str()) << "caoa " << command << ": " << line;
    }
  }
  EXPECT_GT(checked, 10);  // The pattern does match lines with an explanation in parentheses.
}

// (No fixture: this test needs no library.)
TEST(DataCliHelp, HelpTextsNameTheCommandAndShowEveryDefault) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"train capcm",
       {"Usage: caoa train capcm", "--batch-size INT=8", "--lr FLOAT=0.0005",
        "--weight-decay FLOAT=0.0005", "--seed UINT=1", "--schedule TEXT:{step,cosine}=step",
        "--decoder TEXT:{seed-upsample,pcn}=seed-upsample", "--epochs INT=200"}},
      {"train sem",
       {"Usage: caoa train sem", "--batch-size INT=", "--lr FLOAT=0.0001", "--seed UINT=1",
        "--weight-decay FLOAT=", "--epochs INT=150", "--cad-points INT=2048", "--no-resume ",
        "--architecture TEXT:{transformer,ptv3}=transformer",
        "--configuration TEXT:{compact,paper}=compact"}},
      {"train ocam", {"Usage: caoa train ocam", "--batch-size INT=16", "--grid INT=32"}},
      {"train retrieval", {"Usage: caoa train retrieval", "--lr FLOAT="}},
      {"eval-pose", {"Usage: caoa eval-pose", "--cad-points INT=2048"}},
      {"eval-sem", {"Usage: caoa eval-sem", "--cad-points INT=2048", "--weights TEXT REQUIRED"}},
      {"eval-retrieval",
       {"Usage: caoa eval-retrieval", "--split TEXT:{held-out,val,test,train}=held-out"}},
      {"dataset s2c", {"Usage: caoa dataset s2c", "--target-points INT=16384", "--seed UINT=2024"}},
      {"dataset sn-indoor",
       {"Usage: caoa dataset sn-indoor", "--difficulty TEXT:{easy,medium,hard}=medium"}},
      {"dataset view", {"Usage: caoa dataset view", "--count INT=6", "--name TEXT=s2c"}},
      {"simulate", {"Usage: caoa simulate", "--pictures INT=2"}},
      {"eval-completion", {"Usage: caoa eval-completion", "--batch-size INT=8"}},
  };
  for (const auto& [command, expected] : cases) {
    const RunResult help = RunCaoaInProcess(command + " --help");
    EXPECT_EQ(help.exit_code, 0) << command << ": " << help.output;
    for (const std::string& part : expected) {
      EXPECT_TRUE(Contains(help.output, part)) << command << ": no '" << part << "' in\n"
                                               << help.output;
    }
    EXPECT_FALSE(Contains(help.output, "{false}")) << command << ":\n" << help.output;
    EXPECT_FALSE(Contains(help.output, "caoa train-")) << command << ":\n" << help.output;
    EXPECT_FALSE(Contains(help.output, "by train-")) << command << ":\n" << help.output;
  }
}

// PCN's partials are whole depth views: --difficulty is refused, not accepted and ignored.
TEST_F(DataCli, PcnRefusesDifficultyAndCropsCheckTheirNames) {
  const RunResult pcn = RunCaoa("dataset pcn --cad " + Library() + " --out " + dir_.File("ds") +
                                " --difficulty hard --max-models 2 --views 1");
  EXPECT_EQ(pcn.exit_code, 2) << pcn.output;
  EXPECT_TRUE(Contains(pcn.output, "--difficulty")) << pcn.output;
  EXPECT_FALSE(DirectoryExists(dir_.File("ds")));
  const RunResult bad = RunCaoa("dataset shapenet55 --cad " + Library() + " --out " +
                                dir_.File("ds") + " --difficulty extreme");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

// The broken OBJ is skipped with one warning, its bytes escaped, by the synthetic builders (the
// fixture's sn-indoor build passed) and by the trainings.
TEST_F(DataCli, BrokenObjIsSkippedWithAnEscapedWarning) {
  const RunResult pcn = RunCaoa("dataset pcn --cad " + Library() + " --out " + dir_.File("ds") +
                                " --max-models 3 --views 1");
  ASSERT_EQ(pcn.exit_code, 0) << pcn.output;
  EXPECT_TRUE(Contains(pcn.output, "CAD model " + *broken_key_ + " skipped")) << pcn.output;
  EXPECT_TRUE(Contains(pcn.output, "\\x89PNG")) << pcn.output;
  EXPECT_TRUE(Contains(pcn.output, "skipped 1 models: 1 unreadable")) << pcn.output;
  for (char c : pcn.output) {
    const unsigned char byte = static_cast<unsigned char>(c);
    ASSERT_TRUE(byte == '\n' || byte == '\r' || byte == '\t' || (byte >= 0x20 && byte < 0x7f))
        << "raw byte " << int(byte) << " in the output";
  }
  const RunResult sem = RunCaoa("train sem --library " + Library() + " --out " + dir_.File("sem") +
                                " --epochs 1 --batch-size 4 --cad-points 128 "
                                "--threads 1");
  ASSERT_EQ(sem.exit_code, 0) << sem.output;
  EXPECT_TRUE(Contains(sem.output, "CAD model " + *broken_key_ + " skipped")) << sem.output;
  EXPECT_TRUE(Contains(sem.output, "SEM: no test samples")) << sem.output;
  EXPECT_TRUE(Contains(sem.output, "not evaluated")) << sem.output;
  // The weights of the run can be exported into a folder that does not exist yet.
  const std::string weights = dir_.File("new/folder/sem.pt");
  const RunResult exported =
      RunCaoa("export-weights --checkpoint " + dir_.File("sem/sem.ckpt") + " --out " + weights);
  EXPECT_EQ(exported.exit_code, 0) << exported.output;
  EXPECT_TRUE(FileExists(weights)) << exported.output;
  // An unwritable destination is named as such, not as a refused checkpoint.
  const RunResult refused = RunCaoa("export-weights --checkpoint " + dir_.File("sem/sem.ckpt") +
                                    " --out " + UnwritableFolder() + "/sem.pt");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_TRUE(Contains(refused.output, "not writable")) << refused.output;
  EXPECT_FALSE(Contains(refused.output, "not an OCAM")) << refused.output;
}

TEST_F(DataCli, SplitsWithoutTestSamplesAreNotEvaluated) {
  const std::string data = "--library " + Library() + " --dataset-dir " + Datasets() +
                           " --dataset-name sn-indoor --max-samples 4 --cad-points 128";
  const RunResult retrieval =
      RunCaoa("train retrieval " + data + " --out " + dir_.File("retrieval") +
              " --epochs 1 --batch-size 4 "
              "--threads 1");
  ASSERT_EQ(retrieval.exit_code, 0) << retrieval.output;
  EXPECT_TRUE(Contains(retrieval.output, "retrieval: no test samples: not evaluated"))
      << retrieval.output;
  EXPECT_FALSE(Contains(retrieval.output, "0.0%")) << retrieval.output;
  const RunResult retrieval_eval = RunCaoa("eval-retrieval " + data + " --use-partial --weights " +
                                           dir_.File("retrieval/retrieval.ckpt"));
  EXPECT_EQ(retrieval_eval.exit_code, 2) << retrieval_eval.output;
  EXPECT_TRUE(Contains(retrieval_eval.output, "no held-out samples")) << retrieval_eval.output;
  const RunResult ocam = RunCaoa("train ocam " + data + " --out " + dir_.File("ocam") +
                                 " --epochs 1 --batch-size 4 --grid 16 --threads 1");
  ASSERT_EQ(ocam.exit_code, 0) << ocam.output;
  EXPECT_TRUE(Contains(ocam.output, "OCAM on the test split: no test samples: not evaluated"))
      << ocam.output;
  // The sparse backbone trains through the same command; its options land in the checkpoint.
  const RunResult sparse = RunCaoa("train ocam " + data + " --out " + dir_.File("ocam_sparse") +
                                   " --epochs 1 --batch-size 4 --threads 1 --backbone sparse "
                                   "--backbone-config compact");
  ASSERT_EQ(sparse.exit_code, 0) << sparse.output;
  const RunResult info = RunCaoa("weights-info " + dir_.File("ocam_sparse/ocam.ckpt"));
  EXPECT_TRUE(Contains(info.output, "backbone=sparse backbone_config=compact")) << info.output;
  EXPECT_NE(RunCaoa("train ocam " + data + " --out " + dir_.File("ocam_bad") + " --backbone nope")
                .exit_code,
            0);
  const RunResult pose = RunCaoa("eval-pose " + data + " --model " + dir_.File("ocam/ocam.ckpt"));
  EXPECT_EQ(pose.exit_code, 2) << pose.output;
  EXPECT_TRUE(Contains(pose.output, "no test samples")) << pose.output;
  const RunResult capcm =
      RunCaoa("train capcm --data " + Datasets() + " --name snindoor --out " + dir_.File("capcm") +
              " --epochs 1 --batch-size 2 --max-batches 1 --target-points 256 --object-points 128 "
              "--context-points 0 --threads 1");
  ASSERT_EQ(capcm.exit_code, 0) << capcm.output;
  EXPECT_TRUE(Contains(capcm.output, "val: no test samples in split 'test': not evaluated"))
      << capcm.output;
  EXPECT_FALSE(Contains(capcm.output, "nan")) << capcm.output;
}

// An unwritable --out stops a training before its first epoch (and before the data is read).
TEST_F(DataCli, UnwritableOutStopsATrainingAtOnce) {
  const std::string out = UnwritableFolder();
  for (const std::string& command :
       {"train sem --library " + Library() + " --epochs 1 --cad-points 128",
        "train retrieval --library " + Library() + " --dataset-dir " + Datasets() +
            " --dataset-name snindoor --epochs 1",
        "train capcm --data " + Datasets() + " --name snindoor --epochs 1"}) {
    const RunResult run = RunCaoa(command + " --out " + out);
    EXPECT_EQ(run.exit_code, 2) << command << ": " << run.output;
    EXPECT_TRUE(Contains(run.output, out + ": output folder is not writable")) << run.output;
    EXPECT_FALSE(Contains(run.output, "epoch")) << command << ": " << run.output;
  }
}

TEST_F(DataCli, DatasetViewFindsTheSetByItsKindName) {
  const std::string png = dir_.File("view.png");
  const RunResult view =
      RunCaoa("dataset view --dataset " + Datasets() + " --name sn-indoor --count 2 --out " + png);
  EXPECT_EQ(view.exit_code, 0) << view.output;
  EXPECT_TRUE(FileExists(png));
  const RunResult missing =
      RunCaoa("dataset view --dataset " + Datasets() + " --name pcn --out " + png);
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_TRUE(Contains(missing.output, "datasets in the folder: snindoor")) << missing.output;
}

// A wrong --compare-real stops `caoa simulate` before it generates anything.
TEST(DataCliSimulate, SimulateChecksCompareRealFirst) {
  ScopedTempDir dir;
  const RunResult run = RunCaoa("simulate --world tiny --out " + dir.File("world") +
                                " --compare-real " + dir.File("nowhere"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Contains(run.output, dir.File("nowhere") + ": --compare-real: folder not found"))
      << run.output;
  EXPECT_FALSE(DirectoryExists(dir.File("world/scans"))) << run.output;
}

// No pair: exit 0 (a shard may be empty), one "empty dataset" warning, one line for the scans
// without a folder, the missing CAD models listed.
TEST_F(DataCli, EmptyS2cDatasetIsOneWarningNotOneLinePerScan) {
  CreateDirectories(dir_.File("annotations"));
  for (int k = 0; k < 30; ++k) {
    ScanAnnotation scan;
    char id[32];
    std::snprintf(id, sizeof(id), "scene%04d_00", k);
    scan.id_scan = id;
    AlignedModel model;
    model.catid_cad = "03001627";
    model.id_cad = "0123456789abcdef0123456789abcdef";
    model.scannet_instance_id = 0;
    scan.aligned_models.push_back(model);
    WriteS2cScene(dir_.File("annotations/s2c_v2_completion_" + scan.id_scan + ".json"), scan);
  }
  CreateDirectories(dir_.File("scans"));
  const RunResult run =
      RunCaoa("dataset s2c --scans " + dir_.File("scans") + " --annotations " +
              dir_.File("annotations") + " --cad " + Library() + " --out " + dir_.File("s2c"));
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "warning: empty dataset")) << run.output;
  EXPECT_TRUE(Contains(run.output, "30 of 30 scans have no folder")) << run.output;
  EXPECT_TRUE(Contains(run.output, "scans without a folder in --scans: 30 of 30")) << run.output;
  int lines = 0;
  for (char c : run.output) lines += c == '\n';
  EXPECT_LT(lines, 20) << run.output;
}

// The real S2C-Completion folder (1,505 scans) against the one real scan and the six real CAD
// models: one summary, the flat models named once, no line per scan.
TEST(DataCliReal, RealAnnotationFolderGivesOneSummary) {
  CAOA_REQUIRE_REAL_DATA();
  ScopedTempDir dir;
  const std::string real = RealDataDir();
  const RunResult run = RunCaoa("dataset s2c --scans " + real + "/scannet --annotations " + real +
                                "/s2c_completion/per_scene --cad " + real + "/shapenet --out " +
                                dir.File("s2c") + " --target-points 256");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "74 flat models")) << run.output;
  EXPECT_TRUE(
      Contains(run.output, "scene0006_01 model 3 (03211117_28b6e44e37586fd797e8123bbbc761d8)"))
      << run.output;
  EXPECT_TRUE(Contains(run.output, "1504 of 1505 scans have no folder")) << run.output;
  EXPECT_TRUE(Contains(run.output, "17 CAD models are not in the CAD library")) << run.output;
  EXPECT_TRUE(Contains(run.output, "warning: empty dataset")) << run.output;
  int lines = 0;
  for (char c : run.output) lines += c == '\n';
  EXPECT_LT(lines, 30) << run.output;
}

// `caoa simulate --compare-real` over the 1,505 real files: the table reports the flat models.
TEST(DataCliReal, SimulateComparesWithEveryRealAnnotationFile) {
  CAOA_REQUIRE_REAL_DATA();
  ScopedTempDir dir;
  const RunResult run = RunCaoa(
      "simulate --world tiny --scenes 1 --objects 3 --frames 8 "
      "--pictures 0 --out " +
      dir.File("world") + " --compare-real " + RealDataDir() + "/s2c_completion/per_scene");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "| scans | 1 | 1505 |")) << run.output;
  EXPECT_TRUE(Contains(run.output, "| 14218 |")) << run.output;
  EXPECT_TRUE(Contains(run.output, "counted as they are | 0 in 0 scans | 74 in 58 scans |"))
      << run.output;
}

}  // namespace
}  // namespace caoa
