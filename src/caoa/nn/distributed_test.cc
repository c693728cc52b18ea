#include "caoa/nn/distributed.h"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "caoa/nn/train_loop.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"
#include "caoa/util/string.h"

extern char** environ;

namespace caoa {
namespace {

TEST(Distributed, ShardsCoverEveryPositionOncePerEpoch) {
  for (const size_t n : {1u, 7u, 37u, 64u}) {
    for (const size_t batch : {1u, 3u, 8u}) {
      for (const int world : {1, 2, 3}) {
        std::vector<int> seen(n, 0);
        std::vector<std::vector<BatchShard>> per_rank;
        for (int rank = 0; rank < world; ++rank)
          per_rank.push_back(ShardBatches(n, batch, rank, world));
        for (int rank = 0; rank < world; ++rank) {
          ASSERT_EQ(per_rank[rank].size(), (n + batch - 1) / batch);
          for (size_t b = 0; b < per_rank[rank].size(); ++b) {
            const BatchShard& s = per_rank[rank][b];
            EXPECT_EQ(s.begin, b * batch);
            EXPECT_EQ(s.end, std::min(n, (b + 1) * batch));
            EXPECT_LE(s.begin, s.local_begin);
            EXPECT_LE(s.local_end, s.end);
            // Parts are balanced (sizes differ by at most one) and follow each other by rank.
            EXPECT_LE(s.local_size(), (s.global_size() + world - 1) / world);
            if (rank > 0) {
              EXPECT_EQ(per_rank[rank - 1][b].local_end, s.local_begin);
            }
            for (size_t i = s.local_begin; i < s.local_end; ++i) ++seen[i];
          }
        }
        for (size_t i = 0; i < n; ++i) EXPECT_EQ(seen[i], 1) << n << " " << batch << " " << world;
      }
    }
  }
  EXPECT_THROW(ShardBatches(4, 2, 2, 2), Error);
}

TEST(Distributed, OptionsAreChecked) {
  DistributedOptions options;
  options.world_size = 2;
  options.rank = 2;
  EXPECT_THROW(options.Check(), InputError);
  options.rank = 1;
  options.master_port = 70000;
  EXPECT_THROW(options.Check(), InputError);
  options.master_port = 29500;
  EXPECT_NO_THROW(options.Check());
  TrainLoopOptions loop;
  loop.distributed.world_size = 4;
  loop.batch_size = 3;
  EXPECT_THROW(loop.Check(), InputError);  // A rank without a sample in every full batch.
}

TEST(Distributed, LauncherEnvironment) {
  setenv("RANK", "1", 1);
  setenv("WORLD_SIZE", "3", 1);
  setenv("MASTER_ADDR", "node7", 1);
  setenv("MASTER_PORT", "29611", 1);
  DistributedOptions options;
  ApplyLauncherEnvironment(&options);
  EXPECT_EQ(options.rank, 1);
  EXPECT_EQ(options.world_size, 3);
  EXPECT_EQ(options.master_addr, "node7");
  EXPECT_EQ(options.master_port, 29611);
  setenv("WORLD_SIZE", "two", 1);
  EXPECT_THROW(ApplyLauncherEnvironment(&options), InputError);
  for (const char* name : {"RANK", "WORLD_SIZE", "MASTER_ADDR", "MASTER_PORT"}) unsetenv(name);
}

TEST(Distributed, OneProcessLeavesEverythingUntouched) {
  DataParallel parallel;  // world_size 1: nothing connected.
  EXPECT_FALSE(parallel.enabled());
  torch::nn::Linear net(3, 2);
  net->weight.mutable_grad() = torch::ones({2, 3});
  parallel.AverageGradients(*net, 1, 4);
  EXPECT_TRUE(torch::equal(net->weight.grad(), torch::ones({2, 3})));
  EXPECT_FALSE(net->bias.grad().defined());
  EXPECT_EQ(parallel.Sum({1.5, 2.0}), (std::vector<double>{1.5, 2.0}));
  std::string bytes = "abc";
  parallel.BroadcastBytes(&bytes);
  EXPECT_EQ(bytes, "abc");
  EXPECT_EQ(parallel.stats().gradient_reductions, 0);
}

// The tiny network every rank trains: regression of 3 targets from 6 inputs through an MLP with
// a LayerNorm (several small parameter tensors: the bucketing is exercised with 1 KiB buckets).
constexpr size_t kSamples = 37;  // Global batches of 8: the last one has 5 (parts 2 + 3).
constexpr int kBatch = 8;

struct Tiny : torch::nn::Module {
  Tiny() {
    a = register_module("a", torch::nn::Linear(6, 24));
    norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({24})));
    b = register_module("b", torch::nn::Linear(24, 24));
    c = register_module("c", torch::nn::Linear(24, 3));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    return c(torch::relu(b(torch::relu(norm(a(x))))));
  }
  torch::nn::Linear a{nullptr}, b{nullptr}, c{nullptr};
  torch::nn::LayerNorm norm{nullptr};
};

struct TinyRun {
  std::vector<float> weights;                      // Every parameter, flattened, in order.
  std::vector<std::vector<int64_t>> step_samples;  // The samples of this rank, per step.
  TrainLoopResult result;
};

// Trains `epochs` epochs (resuming <dir>/tiny.ckpt when dir is set and has one). When
// `die_at_step` >= 0, rank 1 kills itself (SIGKILL) or hangs there (`hang`).
TinyRun TrainTiny(const DistributedOptions& distributed, int epochs, const std::string& dir,
                  int die_at_step = -1, bool hang = false) {
  torch::manual_seed(5);
  Tiny net;
  Rng data_rng(11);
  std::vector<float> inputs, targets;
  for (size_t i = 0; i < kSamples * 6; ++i) inputs.push_back(data_rng.Uniform(-1, 1));
  const torch::Tensor x = torch::tensor(inputs).view({static_cast<int64_t>(kSamples), 6});
  const torch::Tensor y = torch::sin(x.narrow(1, 0, 3) * 2) + x.narrow(1, 3, 3).pow(2);
  torch::optim::AdamW optimizer(net.parameters(), torch::optim::AdamWOptions(0.01));
  TinyRun run;
  TrainingHooks hooks;
  hooks.steps_per_epoch = (kSamples + kBatch - 1) / kBatch;
  int step = 0;
  hooks.train_epoch = [&](int epoch, DataParallel& parallel, Progress* progress) {
    std::vector<int64_t> order(kSamples);
    for (size_t i = 0; i < kSamples; ++i) order[i] = static_cast<int64_t>(i);
    Rng rng(DeriveSeed(3, "tiny_order", epoch));
    for (size_t i = order.size(); i > 1; --i)
      std::swap(order[i - 1], order[rng.UniformInt(0, i - 1)]);
    double loss_sum = 0;
    for (const BatchShard& shard : parallel.Batches(kSamples, kBatch)) {
      if (step++ == die_at_step && parallel.rank() == 1) {
        if (hang) std::this_thread::sleep_for(std::chrono::hours(1));
        raise(SIGKILL);
      }
      const std::vector<int64_t> local(order.begin() + shard.local_begin,
                                       order.begin() + shard.local_end);
      run.step_samples.push_back(local);
      optimizer.zero_grad();
      if (!local.empty()) {
        const torch::Tensor index = torch::tensor(local);
        const torch::Tensor loss =
            (net.forward(x.index_select(0, index)) - y.index_select(0, index)).pow(2).mean();
        loss.backward();
        loss_sum += loss.item<double>() * local.size();
      }
      parallel.AverageGradients(net, local.size(), shard.global_size());
      optimizer.step();
      progress->Advance();
    }
    return parallel.Sum({loss_sum})[0] / kSamples;
  };
  TrainLoopOptions options;
  options.epochs = epochs;
  options.batch_size = kBatch;
  options.learning_rate = 0.01;
  options.min_learning_rate = 0.001;
  options.num_threads = 1;
  options.output_dir = dir;
  options.distributed = distributed;
  options.distributed.bucket_bytes = 1024;
  NetworkOptionValues values;
  values.ints = {{"hidden", 24}};
  run.result = RunTrainingLoop(options, NamedTrainingRun(dir, "tiny", "tiny", values), net,
                               optimizer, hooks);
  for (const torch::Tensor& p : net.parameters()) {
    const torch::Tensor flat = p.detach().reshape({-1}).contiguous();
    run.weights.insert(run.weights.end(), flat.data_ptr<float>(),
                       flat.data_ptr<float>() + flat.numel());
  }
  return run;
}

// A worker is this test binary started again (fork + exec, as sim/world_test.cc does) with
// kWorkerVariable = "<dir>|<rank>|<world>|<epochs>|<init file or port>|<die step>|<hang 0/1>|
// <timeout s>". It writes <dir>/rank<r>.txt (weights, then the samples of each step) or
// <dir>/rank<r>.error.
constexpr char kWorkerVariable[] = "CAOA_DISTRIBUTED_TEST_WORKER";

TEST(Distributed, WorkerProcess) {
  const char* spec = std::getenv(kWorkerVariable);
  if (spec == nullptr) GTEST_SKIP() << "runs only as a rank started by the Distributed tests";
  const std::vector<std::string> f = Split(spec, '|');
  ASSERT_EQ(f.size(), 8u) << spec;
  const std::string dir = f[0];
  DistributedOptions options;
  options.rank = std::stoi(f[1]);
  options.world_size = std::stoi(f[2]);
  if (f[4].find('/') != std::string::npos) {
    options.init_file = f[4];
  } else {
    options.master_port = std::stoi(f[4]);
  }
  options.timeout_s = std::stod(f[7]);
  const std::string out = JoinPaths(dir, StrCat("rank", options.rank));
  try {
    const TinyRun run = TrainTiny(options, std::stoi(f[3]), options.rank == 0 ? dir : "",
                                  std::stoi(f[5]), f[6] == "1");
    std::string text;
    for (const float w : run.weights) {
      char cell[32];
      std::snprintf(cell, sizeof(cell), "%.9g ", w);  // Exact for float32.
      text += cell;
    }
    text += "\n";
    for (const auto& samples : run.step_samples) {
      for (const int64_t s : samples) text += StrCat(s, " ");
      text += "\n";
    }
    WriteTestFile(out + ".txt", text);
  } catch (const std::exception& e) {
    WriteTestFile(out + ".error", e.what());
    std::_Exit(1);
  }
}

pid_t StartRank(const std::string& spec) {
  // Everything the child needs is built before fork(): between fork and exec only execve and
  // _exit.
  const std::string variable = std::string(kWorkerVariable) + "=" + spec;
  std::vector<char*> environment;
  for (char** entry = environ; *entry != nullptr; ++entry) environment.push_back(*entry);
  environment.push_back(const_cast<char*>(variable.c_str()));
  environment.push_back(nullptr);
  char name[] = "distributed_test_rank";
  char filter[] = "--gtest_filter=Distributed.WorkerProcess";
  char* const arguments[] = {name, filter, nullptr};
  const pid_t pid = fork();
  if (pid == 0) {
    execve("/proc/self/exe", arguments, environment.data());
    _exit(127);
  }
  return pid;
}

// Waits for `pid` at most `seconds`; its exit code, or -1 after a signal, or -2 when it was
// still running (it is then killed).
int WaitFor(pid_t pid, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    usleep(20000);
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -2;
}

int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  CAOA_CHECK(bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0);
  socklen_t length = sizeof(address);
  CAOA_CHECK(getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0);
  close(fd);
  return ntohs(address.sin_port);
}

struct RankOutput {
  std::vector<float> weights;
  std::vector<std::vector<int64_t>> step_samples;
};

RankOutput ReadRank(const std::string& path) {
  RankOutput out;
  const std::vector<std::string> lines = Split(ReadFileToString(path), '\n');
  for (size_t l = 0; l < lines.size(); ++l) {
    std::vector<std::string> cells;
    for (const std::string& c : Split(lines[l], ' ')) {
      if (!c.empty()) cells.push_back(c);
    }
    if (l == 0) {
      for (const std::string& c : cells) out.weights.push_back(std::stof(c));
    } else if (!lines[l].empty() || l + 1 < lines.size()) {
      std::vector<int64_t> samples;
      for (const std::string& c : cells) samples.push_back(std::stoll(c));
      out.step_samples.push_back(samples);
    }
  }
  return out;
}

double MaxDifference(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    worst = std::max(worst, std::abs(static_cast<double>(a[i]) - b[i]));
  }
  return worst;
}

// Weights after 2 epochs (10 steps) of 2 ranks with global batch 8 (parts 4 + 4, the last
// 2 + 3) equal one process with batch 8 within 1e-6 (float32 gradient sums in another order,
// through 10 AdamW steps; 6e-8 observed on 2026-12-18); the two ranks' samples of every step,
// rank 0's first, are exactly the one process's batch.
constexpr double kWeightTolerance = 1e-6;

TEST(Distributed, TwoRanksEqualOneProcessWithTheGlobalBatch) {
  ScopedTempDir dir;
  const std::string store = dir.File("store");
  std::vector<pid_t> ranks;
  for (int rank = 0; rank < 2; ++rank) {
    ranks.push_back(StartRank(StrCat(dir.path(), "|", rank, "|2|2|", store, "|-1|0|60")));
  }
  for (const pid_t pid : ranks) ASSERT_EQ(WaitFor(pid, 120), 0);
  const RankOutput r0 = ReadRank(dir.File("rank0.txt")), r1 = ReadRank(dir.File("rank1.txt"));
  const TinyRun one = TrainTiny({}, 2, "");
  ASSERT_EQ(one.step_samples.size(), 10u);
  ASSERT_EQ(r0.step_samples.size(), 10u);
  ASSERT_EQ(r1.step_samples.size(), 10u);
  for (size_t s = 0; s < one.step_samples.size(); ++s) {
    std::vector<int64_t> both = r0.step_samples[s];
    both.insert(both.end(), r1.step_samples[s].begin(), r1.step_samples[s].end());
    EXPECT_EQ(both, one.step_samples[s]) << "step " << s;
  }
  const double difference = MaxDifference(r0.weights, one.weights);
  std::printf("2 ranks vs 1 process, %zu weights after 10 steps: max |difference| %.3g\n",
              one.weights.size(), difference);
  EXPECT_LT(difference, kWeightTolerance);
  EXPECT_EQ(r0.weights, r1.weights);  // The ranks hold the same weights.
  // Rank 0 alone wrote the checkpoint and the log; resumed in one process to 3 epochs it matches
  // one process that ran 2 epochs and resumed to 3 (a different world size on resume; the
  // schedule depends on --epochs, so not a 3-epoch run).
  ASSERT_TRUE(FileExists(dir.File("tiny.ckpt")));
  ASSERT_TRUE(FileExists(dir.File("tiny_log.csv")));
  const TinyRun resumed = TrainTiny({}, 3, dir.path());
  EXPECT_EQ(resumed.result.first_epoch_run, 3);
  ASSERT_EQ(resumed.result.history.size(), 3u);
  ScopedTempDir reference;
  TrainTiny({}, 2, reference.path());
  const TinyRun three = TrainTiny({}, 3, reference.path());
  EXPECT_LT(MaxDifference(resumed.weights, three.weights), kWeightTolerance);
  // ...and a one-process checkpoint resumes on 2 ranks.
  ScopedTempDir second;
  TrainTiny({}, 2, second.path());
  const std::string store2 = second.File("store");
  ranks.clear();
  for (int rank = 0; rank < 2; ++rank) {
    ranks.push_back(StartRank(StrCat(second.path(), "|", rank, "|2|3|", store2, "|-1|0|60")));
  }
  for (const pid_t pid : ranks) ASSERT_EQ(WaitFor(pid, 120), 0);
  const RankOutput s0 = ReadRank(second.File("rank0.txt")), s1 = ReadRank(second.File("rank1.txt"));
  EXPECT_EQ(s0.step_samples.size(), 5u);  // Epoch 3 only.
  EXPECT_LT(MaxDifference(s0.weights, three.weights), kWeightTolerance);
  EXPECT_EQ(s0.weights, s1.weights);
}

// A rank that dies (SIGKILL) or hangs in the middle of an epoch: the other one fails with an
// error naming itself and the collective, within the timeout, and writes nothing half-way.
TEST(Distributed, DeadOrHungRankFailsTheOtherWithAClearError) {
  for (const bool hang : {false, true}) {
    SCOPED_TRACE(hang ? "hung rank" : "killed rank");
    ScopedTempDir dir;
    const int port = FreePort();
    const auto start = std::chrono::steady_clock::now();
    const pid_t r0 = StartRank(StrCat(dir.path(), "|0|2|2|", port, "|2|", hang ? 1 : 0, "|4"));
    const pid_t r1 = StartRank(StrCat(dir.path(), "|1|2|2|", port, "|2|", hang ? 1 : 0, "|4"));
    EXPECT_EQ(WaitFor(r0, 60), 1);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(WaitFor(r1, hang ? 0.1 : 30), hang ? -2 : -1);  // Killed by itself, or by us.
    const std::string error = ReadFileToString(dir.File("rank0.error"));
    EXPECT_NE(error.find("distributed training, rank 0 of 2: gradient all-reduce failed"),
              std::string::npos)
        << error;
    EXPECT_LT(seconds, 40) << error;
    std::printf("%s after %.1f s: %s\n", hang ? "hung rank" : "killed rank", seconds,
                error.c_str());
    EXPECT_FALSE(FileExists(dir.File("tiny.ckpt")));  // Died in epoch 1: no checkpoint yet.
  }
}

}  // namespace
}  // namespace caoa
