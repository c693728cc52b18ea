// Kill-part-way tests (docs/reliability.md, "Crash safety and resume"): a `caoa` job is started
// as a child process, SIGKILLed at chosen moments (while a temporary output is being written,
// right after a checkpoint appeared, after a number of epochs), and then
//   - its output folder holds only complete results under their final names (each one is loaded
//     and verified) and temporary files that no reader takes for a result;
//   - `--resume` finishes the job, and the result equals that of an uninterrupted run with the
//     same seed (byte-identical for datasets, identical weights for networks).
// The moments are chosen by watching the output folder, never by timing: whenever the child
// happens to be when the condition is seen, the checks must hold.
#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "caoa/align/sem.h"
#include "caoa/align/torch_ops.h"
#include "caoa/capcm/model.h"
#include "caoa/dataset/storage.h"
#include "caoa/render/image.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/shard.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

std::string Join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string text;
  for (size_t i = 0; i < parts.size(); ++i) text += (i > 0 ? separator : "") + parts[i];
  return text;
}

// ---------------------------------------------------------------------------------------------
// Child processes.

struct Outcome {
  bool killed = false;  // Ended by our SIGKILL (not by finishing first).
  int exit_code = -1;   // When it exited by itself.
};

// Runs `caoa args...` with stdout and stderr appended to `log_path`. While it runs, calls
// `kill_when` about every half millisecond and SIGKILLs the child as soon as it returns true.
// A child that neither ends nor is killed within `timeout_s` (a hang) is killed and fails the test.
Outcome RunCaoaKilledWhen(const std::vector<std::string>& args, const std::string& log_path,
                          const std::function<bool()>& kill_when, double timeout_s = 900) {
  std::vector<std::string> argv_strings = {CAOA_BINARY};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& text : argv_strings) argv.push_back(text.data());
  argv.push_back(nullptr);
  // Everything the child needs is prepared before fork(): after it, only async-signal-safe calls.
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  Outcome outcome;
  if (pid < 0) {
    ADD_FAILURE() << "fork failed";
    return outcome;
  }
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (true) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    const bool hang = std::chrono::steady_clock::now() > deadline;
    if (hang || (kill_when && kill_when())) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      if (hang) {
        ADD_FAILURE() << "caoa " << Join(args, " ") << ": still running after " << timeout_s
                      << " s; killed";
      }
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  // The child may have finished between the condition and the kill: then it exited normally.
  outcome.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  outcome.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return outcome;
}

Outcome RunCaoaToEnd(const std::vector<std::string>& args, const std::string& log_path) {
  return RunCaoaKilledWhen(args, log_path, nullptr);
}

std::string Tail(const std::string& log_path) {
  if (!FileExists(log_path)) return "(no log)";
  const std::string text = ReadFileToString(log_path);
  return text.size() > 3000 ? text.substr(text.size() - 3000) : text;
}

// ---------------------------------------------------------------------------------------------
// Output folders.

bool IsTemporaryName(const std::string& name) { return name.find(".tmp.") != std::string::npos; }

std::vector<std::string> FileNames(const std::string& dir) {
  std::vector<std::string> names;
  if (!DirectoryExists(dir)) return names;
  for (const std::string& path : ListFiles(dir)) names.push_back(Basename(path));
  return names;
}

bool AnyTemporaryFile(const std::string& dir, const std::string& prefix) {
  // Also called from the poll loop: a folder that is being created is simply "no".
  DIR* handle = opendir(dir.c_str());
  if (handle == nullptr) return false;
  bool found = false;
  while (const dirent* entry = readdir(handle)) {
    const std::string name = entry->d_name;
    if (StartsWith(name, prefix) && IsTemporaryName(name)) found = true;
  }
  closedir(handle);
  return found;
}

// Size of the largest temporary file `<prefix>*.tmp.*` in `dir` (0 when none).
uint64_t LargestTemporaryFile(const std::string& dir, const std::string& prefix) {
  DIR* handle = opendir(dir.c_str());
  if (handle == nullptr) return 0;
  uint64_t largest = 0;
  while (const dirent* entry = readdir(handle)) {
    const std::string name = entry->d_name;
    if (!StartsWith(name, prefix) || !IsTemporaryName(name)) continue;
    struct stat info;
    if (stat(JoinPaths(dir, name).c_str(), &info) == 0) {
      largest = std::max<uint64_t>(largest, static_cast<uint64_t>(info.st_size));
    }
  }
  closedir(handle);
  return largest;
}

// Data rows of a training CSV (its lines after the header); 0 when absent or being replaced.
int CsvRows(const std::string& path) {
  if (!FileExists(path)) return 0;
  std::string text;
  try {
    text = ReadFileToString(path);
  } catch (const Error&) {
    return 0;
  }
  const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  return std::max(0, lines - 1);
}

// Every data row of a training CSV, without its `seconds` column (which differs between runs).
// Also checks the file is whole: a header, one complete line per epoch, epochs 1, 2, ...
std::vector<std::string> CsvRowsWithoutSeconds(const std::string& path) {
  const std::string text = ReadFileToString(path);
  EXPECT_TRUE(!text.empty() && text.back() == '\n') << path << ": last line incomplete";
  std::vector<std::string> lines = Split(text, '\n');
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  EXPECT_FALSE(lines.empty()) << path << ": no header";
  if (lines.empty()) return {};
  const std::vector<std::string> header = Split(lines[0], ',');
  const auto seconds = std::find(header.begin(), header.end(), "seconds");
  std::vector<std::string> rows;
  for (size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> fields = Split(lines[i], ',');
    EXPECT_EQ(fields.size(), header.size()) << path << ": line " << i + 1 << ": " << lines[i];
    EXPECT_EQ(fields.empty() ? "" : fields[0], std::to_string(i)) << path << ": epochs out of order";
    if (seconds != header.end() && fields.size() == header.size()) {
      fields.erase(fields.begin() + (seconds - header.begin()));
    }
    rows.push_back(Join(fields, ","));
  }
  return rows;
}

// Every file of `dir` is a temporary file or one of `final_names`.
void ExpectOnlyKnownFiles(const std::string& dir, const std::vector<std::string>& final_names) {
  for (const std::string& name : FileNames(dir)) {
    if (IsTemporaryName(name)) continue;
    EXPECT_NE(std::find(final_names.begin(), final_names.end(), name), final_names.end())
        << dir << ": unexpected file " << name;
  }
}

// ---------------------------------------------------------------------------------------------
// Fixture: a small CAD library, written once per test binary.

class CrashSafety : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared_ = new ScopedTempDir();
    CadLibraryOptions options;
    options.seed = 31;
    options.models_per_large_category = 2;
    options.models_per_small_category = 1;
    options.test_fraction = 0.3;
    WriteCadLibrary(Library(), GenerateCadLibrary(options));
  }
  static void TearDownTestSuite() {
    delete shared_;
    shared_ = nullptr;
  }
  static std::string Library() { return shared_->File("library"); }
  static std::vector<std::string> DatasetArgs(const std::string& out, const std::string& shard) {
    return {"dataset", "sn-indoor", "--cad", Library(), "--out", out, "--name", "sn",
            "--views", "2", "--max-models", "8", "--shard", shard, "--seed", "5"};
  }
  std::string Log(const std::string& name) const { return dir_.File(name + ".log"); }

  static ScopedTempDir* shared_;
  ScopedTempDir dir_;
};

ScopedTempDir* CrashSafety::shared_ = nullptr;

// ---------------------------------------------------------------------------------------------
// (b) Dataset builds.

// After any kill: a shard with a manifest is a complete valid shard; one without is not taken
// for one, and the dataset as a whole does not open while a shard is missing.
void ExpectNoHalfWrittenShard(const std::string& dir, const Shard& shard, int num_shards) {
  const std::string manifest = ShardManifestPath(dir, "sn", shard);
  if (FileExists(manifest)) {
    EXPECT_NO_THROW(DatasetReader::OpenShard(manifest)) << manifest << " is not a whole shard";
  } else {
    EXPECT_FALSE(IsCompleteShard(manifest, "{}"));
    EXPECT_THROW(DatasetReader::Open(dir, "sn"), InputError) << "opened without shard "
                                                             << shard.ToString();
  }
  std::vector<std::string> finals;
  for (int i = 0; i < num_shards; ++i) {
    const Shard s{i, num_shards};
    finals.push_back(Basename(ShardManifestPath(dir, "sn", s)));
    finals.push_back(Basename(ShardBinaryPath(dir, "sn", s)));
  }
  ExpectOnlyKnownFiles(dir, finals);
}

TEST_F(CrashSafety, KilledDatasetBuildResumesToTheSameBytes) {
  // Reference: both shards built without interruption.
  const std::string reference = dir_.File("reference");
  for (const std::string shard : {"0/2", "1/2"}) {
    const Outcome run = RunCaoaToEnd(DatasetArgs(reference, shard), Log("reference"));
    ASSERT_EQ(run.exit_code, 0) << Tail(Log("reference"));
  }
  const Shard shard1{1, 2};
  const uint64_t full_bytes = FileSize(ShardBinaryPath(reference, "sn", shard1));

  // Shard 0 complete, shard 1 killed while its binary file is being written: at its header, at
  // 40% and at 90% of its final size, then right when the binary file got its final name.
  const std::string out = dir_.File("out");
  ASSERT_EQ(RunCaoaToEnd(DatasetArgs(out, "0/2"), Log("out")).exit_code, 0) << Tail(Log("out"));
  int kills = 0;
  const std::string prefix = "sn.1-of-2.caoads";
  for (const uint64_t threshold : {uint64_t{1}, full_bytes * 4 / 10, full_bytes * 9 / 10}) {
    std::vector<std::string> args = DatasetArgs(out, "1/2");
    args.push_back("--resume");
    const Outcome run = RunCaoaKilledWhen(args, Log("out"), [&] {
      return LargestTemporaryFile(out, prefix) >= threshold;
    });
    kills += run.killed;
    if (!run.killed) {
      EXPECT_EQ(run.exit_code, 0) << Tail(Log("out"));
    }
    ExpectNoHalfWrittenShard(out, shard1, 2);
  }
  std::printf("dataset build: %d of 3 runs killed part-way\n", kills);
  EXPECT_GE(kills, 1) << "no build was killed part-way: the checks above tested nothing";
  {
    std::vector<std::string> args = DatasetArgs(out, "1/2");
    args.push_back("--resume");
    const std::string binary = ShardBinaryPath(out, "sn", shard1);
    RunCaoaKilledWhen(args, Log("out"), [&] { return FileExists(binary); });
    ExpectNoHalfWrittenShard(out, shard1, 2);
  }

  // --resume keeps the complete shard 0 untouched and finishes shard 1.
  const std::string manifest0 = ShardManifestPath(out, "sn", Shard{0, 2});
  const std::string before = ReadFileToString(manifest0);
  for (const std::string shard : {"0/2", "1/2"}) {
    std::vector<std::string> args = DatasetArgs(out, shard);
    args.push_back("--resume");
    ASSERT_EQ(RunCaoaToEnd(args, Log("resume")).exit_code, 0) << Tail(Log("resume"));
  }
  EXPECT_NE(Tail(Log("resume")).find("complete; kept (--resume)"), std::string::npos)
      << Tail(Log("resume"));
  EXPECT_EQ(ReadFileToString(manifest0), before);

  // Byte-identical to the uninterrupted build; the dataset opens whole.
  for (int i = 0; i < 2; ++i) {
    const Shard shard{i, 2};
    EXPECT_EQ(ReadFileToString(ShardBinaryPath(out, "sn", shard)),
              ReadFileToString(ShardBinaryPath(reference, "sn", shard)))
        << shard.ToString();
    EXPECT_EQ(ReadFileToString(ShardManifestPath(out, "sn", shard)),
              ReadFileToString(ShardManifestPath(reference, "sn", shard)))
        << shard.ToString();
  }
  EXPECT_EQ(DatasetReader::Open(out, "sn").size(), DatasetReader::Open(reference, "sn").size());
  // Temporary files left by the kills are never listed as results.
  const std::vector<std::string> names = FileNames(out);
  EXPECT_EQ(names.size() - std::count_if(names.begin(), names.end(), IsTemporaryName), 4u);
}

// --resume keeps a shard only when it was built with the same options, the seed included.
TEST_F(CrashSafety, DatasetResumeRebuildsAShardOfAnotherSeed) {
  const std::string out = dir_.File("out");
  const std::vector<std::string> args = DatasetArgs(out, "0/1");
  ASSERT_EQ(RunCaoaToEnd(args, Log("first")).exit_code, 0) << Tail(Log("first"));
  const std::string manifest = ShardManifestPath(out, "sn", Shard{0, 1});
  const std::string first = ReadFileToString(manifest);
  std::vector<std::string> other = args;
  *std::find(other.begin(), other.end(), "5") = "6";  // --seed 6.
  other.push_back("--resume");
  ASSERT_EQ(RunCaoaToEnd(other, Log("second")).exit_code, 0) << Tail(Log("second"));
  EXPECT_EQ(Tail(Log("second")).find("kept (--resume)"), std::string::npos) << Tail(Log("second"));
  EXPECT_EQ(DatasetReader::OpenShard(manifest).shards().front().seed, 6u);
  EXPECT_TRUE(ReadFileToString(manifest) != first) << "the seed-5 manifest was kept";
}

// ---------------------------------------------------------------------------------------------
// (a) CAPCM training.

class CapcmCrashSafety : public CrashSafety {
 protected:
  void SetUp() override {
    data_ = dir_.File("data");
    ASSERT_EQ(RunCaoaToEnd(DatasetArgs(data_, "0/1"), Log("data")).exit_code, 0)
        << Tail(Log("data"));
  }
  std::vector<std::string> TrainArgs(const std::string& out) const {
    return {"train", "capcm", "--data", data_, "--name", "sn", "--out", out,
            "--epochs", std::to_string(kEpochs), "--batch-size", "2", "--target-points", "128",
            "--object-points", "64", "--context-points", "0", "--threads", "1",
            "--max-batches", "2", "--max-val-samples", "2"};
  }
  static constexpr int kEpochs = 4;
  std::string data_;
};

// After any kill: every final name holds a complete, loadable file.
void ExpectCompleteCapcmOutputs(const std::string& out) {
  ExpectOnlyKnownFiles(out, {"checkpoint.pt", "weights.pt", "log.csv", "curve.png"});
  const std::string weights = JoinPaths(out, "weights.pt");
  if (FileExists(weights)) {
    EXPECT_NO_THROW(CapcmModel::Load(weights)) << weights;
  }
  const std::string checkpoint = JoinPaths(out, "checkpoint.pt");
  int checkpoint_epoch = 0;
  if (FileExists(checkpoint)) {
    torch::serialize::InputArchive archive;
    c10::IValue epoch;
    EXPECT_NO_THROW(archive.load_from(checkpoint)) << checkpoint;
    EXPECT_TRUE(archive.try_read("epoch", epoch) && epoch.isInt()) << checkpoint;
    if (epoch.isInt()) checkpoint_epoch = static_cast<int>(epoch.toInt());
    EXPECT_TRUE(FileExists(weights)) << "checkpoint without weights";
  }
  const std::string log = JoinPaths(out, "log.csv");
  if (FileExists(log)) {
    const size_t rows = CsvRowsWithoutSeconds(log).size();
    // The log is written after the checkpoint: at most one epoch behind it.
    EXPECT_TRUE(rows == static_cast<size_t>(checkpoint_epoch) ||
                rows + 1 == static_cast<size_t>(checkpoint_epoch))
        << rows << " log rows, checkpoint after epoch " << checkpoint_epoch;
  }
  const std::string curve = JoinPaths(out, "curve.png");
  if (FileExists(curve)) {
    EXPECT_NO_THROW(ReadPng(curve)) << curve;
  }
}

TEST_F(CapcmCrashSafety, KilledTrainingResumesToTheSameWeights) {
  const std::string reference = dir_.File("reference");
  ASSERT_EQ(RunCaoaToEnd(TrainArgs(reference), Log("reference")).exit_code, 0)
      << Tail(Log("reference"));

  // Kill moments: while the first weights are being written (or right after, should the poll
  // miss the write); while the second checkpoint is being written (or at the latest once the log
  // shows epoch 2); once the log shows 3 epochs. Each later run resumes.
  const std::string out = dir_.File("out");
  const std::string log = JoinPaths(out, "log.csv");
  const std::vector<std::function<bool()>> moments = {
      [&] { return AnyTemporaryFile(out, "weights.pt") || FileExists(JoinPaths(out, "weights.pt")); },
      [&] {
        const int rows = CsvRows(log);
        return rows >= 2 || (rows >= 1 && AnyTemporaryFile(out, "checkpoint.pt"));
      },
      [&] { return CsvRows(log) >= 3; },
  };
  int kills = 0;
  for (size_t i = 0; i < moments.size(); ++i) {
    std::vector<std::string> args = TrainArgs(out);
    if (i > 0) args.push_back("--resume");
    const Outcome run = RunCaoaKilledWhen(args, Log("out"), moments[i]);
    kills += run.killed;
    if (!run.killed) {
      EXPECT_EQ(run.exit_code, 0) << Tail(Log("out"));
    }
    ExpectCompleteCapcmOutputs(out);
  }
  std::printf("CAPCM training: %d of %zu runs killed part-way\n", kills, moments.size());
  EXPECT_GE(kills, 2) << Tail(Log("out"));

  std::vector<std::string> args = TrainArgs(out);
  args.push_back("--resume");
  ASSERT_EQ(RunCaoaToEnd(args, Log("resume")).exit_code, 0) << Tail(Log("resume"));
  EXPECT_NE(Tail(Log("resume")).find("resuming CAPCM training after epoch"), std::string::npos)
      << Tail(Log("resume"));
  ExpectCompleteCapcmOutputs(out);
  // The same final epoch, the same losses, the same weights as the uninterrupted run.
  const std::vector<std::string> rows = CsvRowsWithoutSeconds(JoinPaths(out, "log.csv"));
  ASSERT_EQ(rows.size(), static_cast<size_t>(kEpochs));
  EXPECT_EQ(rows, CsvRowsWithoutSeconds(JoinPaths(reference, "log.csv")));
  const CapcmModel resumed = CapcmModel::Load(JoinPaths(out, "weights.pt"));
  const CapcmModel straight = CapcmModel::Load(JoinPaths(reference, "weights.pt"));
  const CompletionSample sample = DatasetReader::Open(data_, "sn").Read(0);
  EXPECT_EQ(resumed.Complete(sample.object, sample.context),
            straight.Complete(sample.object, sample.context));
}

// ---------------------------------------------------------------------------------------------
// (c) SEM training (the loop shared by SEM, OCAM and retrieval: align/torch_ops.cc).

void ExpectCompleteSemOutputs(const std::string& out) {
  ExpectOnlyKnownFiles(out, {"sem.ckpt", "sem_log.csv", "sem_curve.png", "sem_embeddings.bin"});
  const std::string checkpoint = JoinPaths(out, "sem.ckpt");
  if (FileExists(checkpoint)) {
    EXPECT_NO_THROW(SymmetryEncoder::Load(checkpoint)) << checkpoint;
  }
  const std::string log = JoinPaths(out, "sem_log.csv");
  if (FileExists(log)) CsvRowsWithoutSeconds(log);
  const std::string curve = JoinPaths(out, "sem_curve.png");
  if (FileExists(curve)) {
    EXPECT_NO_THROW(ReadPng(curve)) << curve;
  }
}

TEST_F(CrashSafety, KilledSemTrainingResumesToTheSameWeights) {
  constexpr int kEpochs = 4;
  auto args_for = [&](const std::string& out) {
    return std::vector<std::string>{"train", "sem", "--library", Library(), "--out", out,
                                    "--epochs", std::to_string(kEpochs), "--batch-size", "4",
                                    "--cad-points", "128", "--threads", "1", "--seed", "3"};
  };
  const std::string reference = dir_.File("reference");
  ASSERT_EQ(RunCaoaToEnd(args_for(reference), Log("reference")).exit_code, 0)
      << Tail(Log("reference"));
  const std::string out = dir_.File("out");
  // Kill moments: while the first checkpoint is being written (or right after); once the log
  // shows epoch 2; while the checkpoint of epoch 3 is being written (or at the latest once the
  // log shows the last epoch, before its checkpoint).
  const std::string log = JoinPaths(out, "sem_log.csv");
  const std::vector<std::function<bool()>> moments = {
      [&] { return AnyTemporaryFile(out, "sem.ckpt") || FileExists(JoinPaths(out, "sem.ckpt")); },
      [&] { return CsvRows(log) >= 2; },
      [&] {
        const int rows = CsvRows(log);
        return rows >= kEpochs || (rows >= 3 && AnyTemporaryFile(out, "sem.ckpt"));
      },
  };
  int kills = 0;
  for (const auto& moment : moments) {
    const Outcome run = RunCaoaKilledWhen(args_for(out), Log("out"), moment);
    kills += run.killed;
    if (!run.killed) {
      EXPECT_EQ(run.exit_code, 0) << Tail(Log("out"));
    }
    ExpectCompleteSemOutputs(out);
  }
  std::printf("SEM training: %d of %zu runs killed part-way\n", kills, moments.size());
  EXPECT_GE(kills, 2) << Tail(Log("out"));
  ASSERT_EQ(RunCaoaToEnd(args_for(out), Log("resume")).exit_code, 0) << Tail(Log("resume"));
  EXPECT_NE(Tail(Log("resume")).find("resumed from"), std::string::npos) << Tail(Log("resume"));
  ExpectCompleteSemOutputs(out);
  const std::vector<std::string> rows = CsvRowsWithoutSeconds(JoinPaths(out, "sem_log.csv"));
  ASSERT_EQ(rows.size(), static_cast<size_t>(kEpochs));
  EXPECT_EQ(rows, CsvRowsWithoutSeconds(JoinPaths(reference, "sem_log.csv")));
  // The embeddings of every library model, from the final weights, are the same bytes.
  EXPECT_EQ(ReadFileToString(JoinPaths(out, "sem_embeddings.bin")),
            ReadFileToString(JoinPaths(reference, "sem_embeddings.bin")));
}

// `--no-resume` over a finished run (seed 4), killed in its first epoch once its new log is
// written: the next (resuming) run must not continue the old seed-4 checkpoint under the new log;
// it trains the seed-3 run from the start, as an uninterrupted run does.
TEST_F(CrashSafety, KilledRestartDoesNotResumeTheOldRun) {
  auto args_for = [&](const std::string& out, const std::string& seed) {
    return std::vector<std::string>{"train", "sem", "--library", Library(), "--out", out,
                                    "--epochs", "2", "--batch-size", "4", "--cad-points", "128",
                                    "--threads", "1", "--seed", seed};
  };
  const std::string reference = dir_.File("reference");
  ASSERT_EQ(RunCaoaToEnd(args_for(reference, "3"), Log("reference")).exit_code, 0)
      << Tail(Log("reference"));
  const std::string out = dir_.File("out");
  ASSERT_EQ(RunCaoaToEnd(args_for(out, "4"), Log("old")).exit_code, 0) << Tail(Log("old"));
  std::vector<std::string> restart = args_for(out, "3");
  restart.push_back("--no-resume");
  const std::string log = JoinPaths(out, "sem_log.csv");
  const Outcome killed = RunCaoaKilledWhen(restart, Log("restart"), [&] {
    return FileExists(log) && CsvRows(log) == 1;  // The new run's first row (the old had 2).
  });
  EXPECT_TRUE(killed.killed) << Tail(Log("restart"));
  ExpectCompleteSemOutputs(out);
  ASSERT_EQ(RunCaoaToEnd(args_for(out, "3"), Log("resume")).exit_code, 0) << Tail(Log("resume"));
  EXPECT_EQ(CsvRowsWithoutSeconds(log), CsvRowsWithoutSeconds(JoinPaths(reference, "sem_log.csv")));
  EXPECT_TRUE(ReadFileToString(JoinPaths(out, "sem_embeddings.bin")) ==
              ReadFileToString(JoinPaths(reference, "sem_embeddings.bin")))
      << "the final weights are not those of an uninterrupted seed-3 run";
}

}  // namespace
}  // namespace caoa
