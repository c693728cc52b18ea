#include "caoa/nn/train_loop.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "caoa/nn/tensor_util.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

// A least-squares fit of y = x . (1, -2, 3) with batches that depend on the epoch.
struct Fit {
  explicit Fit(uint64_t seed) {
    torch::manual_seed(seed);
    net = torch::nn::Linear(3, 1);
  }
  TrainLoopResult Train(const TrainLoopOptions& options, const TrainingRun& run) {
    torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(1.0));
    TrainingHooks hooks;
    hooks.steps_per_epoch = 4;
    hooks.train_epoch = [&](int epoch, DataParallel&, Progress* progress) {
      if (epoch == interrupt_at_epoch) throw std::runtime_error("interrupted");
      double sum = 0;
      for (int step = 0; step < 4; ++step) {
        torch::manual_seed(100 * epoch + step);
        const torch::Tensor x = torch::rand({8, 3});
        const torch::Tensor y = torch::matmul(x, torch::tensor({1.0f, -2.0f, 3.0f})).unsqueeze(1);
        optimizer.zero_grad();
        const torch::Tensor loss = (net->forward(x) - y).pow(2).mean();
        loss.backward();
        optimizer.step();
        sum += loss.item<double>();
        progress->Advance();
      }
      return sum / 4;
    };
    hooks.validate = [&](EpochRecord* record) {
      record->validation_loss = net->weight.sum().item<double>();
      record->metrics = {{"bias", net->bias.item<double>()}};
    };
    return RunTrainingLoop(options, run, *net, optimizer, hooks);
  }
  torch::nn::Linear net{nullptr};
  int interrupt_at_epoch = -1;  // Throws at the start of this (0-based) epoch, like a kill.
};

TrainLoopOptions Options(const std::string& dir, int epochs) {
  TrainLoopOptions options;
  options.epochs = epochs;
  options.learning_rate = 0.05;
  options.min_learning_rate = 0.001;
  options.output_dir = dir;
  options.num_threads = 1;
  return options;
}

TrainingRun FitRun(const std::string& dir) {
  NetworkOptionValues values;
  values.ints = {{"inputs", 3}};
  return NamedTrainingRun(dir, "fit", "fit", values);
}

// The CSV without its seconds column.
std::string CsvWithoutSeconds(const std::string& path) {
  std::string result;
  for (const std::string& line : Split(ReadFileToString(path), '\n')) {
    std::vector<std::string> cells = Split(line, ',');
    if (cells.size() > 4) cells.erase(cells.begin() + 4);
    for (const std::string& cell : cells) result += cell + ",";
    result += "\n";
  }
  return result;
}

TEST(TrainLoop, ResumeGivesTheSameResultAsAnUninterruptedRun) {
  ScopedTempDir straight_dir, resumed_dir;
  Fit straight(1);
  const TrainLoopResult a =
      straight.Train(Options(straight_dir.path(), 5), FitRun(straight_dir.path()));
  ASSERT_EQ(a.history.size(), 5u);
  EXPECT_LT(a.history.back().train_loss, a.history.front().train_loss);

  Fit first(1);
  first.interrupt_at_epoch = 2;
  EXPECT_THROW(first.Train(Options(resumed_dir.path(), 5), FitRun(resumed_dir.path())),
               std::runtime_error);
  Fit second(7);  // Other initial weights: the checkpoint's replace them.
  std::vector<size_t> curve;
  TrainLoopOptions more = Options(resumed_dir.path(), 5);
  more.on_epoch_end = [&](const std::vector<EpochRecord>& h) { curve.push_back(h.size()); };
  const TrainLoopResult b = second.Train(more, FitRun(resumed_dir.path()));
  EXPECT_EQ(b.first_epoch_run, 3);
  ASSERT_EQ(b.history.size(), 5u);
  EXPECT_EQ(curve, (std::vector<size_t>{3, 4, 5}));
  EXPECT_EQ(ModuleFingerprint(*second.net), ModuleFingerprint(*straight.net));
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(b.history[i].learning_rate, a.history[i].learning_rate);
    EXPECT_EQ(b.history[i].train_loss, a.history[i].train_loss);
    EXPECT_EQ(b.history[i].metrics, a.history[i].metrics);
  }
  EXPECT_EQ(CsvWithoutSeconds(JoinPaths(resumed_dir.path(), "fit_log.csv")),
            CsvWithoutSeconds(JoinPaths(straight_dir.path(), "fit_log.csv")));
  const CheckpointHeader header = ReadCheckpointHeader(JoinPaths(resumed_dir.path(), "fit.ckpt"));
  EXPECT_EQ(header.epoch, 5);
  EXPECT_EQ(header.history.rows.size(), 5u);
}

TEST(TrainLoop, StartsOverWithoutResumeAndRefusesOtherOptionsOrSeed) {
  ScopedTempDir dir;
  Fit(1).Train(Options(dir.path(), 2), FitRun(dir.path()));
  TrainLoopOptions again = Options(dir.path(), 1);
  again.resume = false;
  const TrainLoopResult fresh = Fit(1).Train(again, FitRun(dir.path()));
  EXPECT_EQ(fresh.first_epoch_run, 1);
  EXPECT_EQ(ReadCheckpointHeader(JoinPaths(dir.path(), "fit.ckpt")).epoch, 1);

  TrainingRun other = FitRun(dir.path());
  other.header.options.ints["inputs"] = 4;
  EXPECT_THROW(Fit(1).Train(Options(dir.path(), 3), other), InputError);
  TrainingRun seeded = FitRun(dir.path());
  seeded.header.seed = 3;  // The checkpoint has no seed (or another one).
  EXPECT_THROW(Fit(1).Train(Options(dir.path(), 3), seeded), InputError);
}

TEST(TrainLoop, SchedulesGiveTheTrainersLearningRates) {
  TrainLoopOptions o;
  o.epochs = 50;
  o.learning_rate = 5e-4;
  o.min_learning_rate = 5e-6;
  o.schedule = LearningRateSchedule::kStep;
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(o, 0), 5e-4);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(o, 19), 5e-4);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(o, 20), 5e-4 * 0.8);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(o, 45), 5e-4 * 0.8 * 0.8);
  o.lr_gamma = 0.01;
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(o, 45), 5e-6);  // The floor.
  o.schedule = LearningRateSchedule::kCosineToLastEpoch;
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(o, 0), 5e-4);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(o, 49), 5e-6);
  o.schedule = LearningRateSchedule::kCosine;
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(o, 0), 5e-4);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(o, 25), CosineLearningRate(5e-4, 5e-6, 25, 50));
  EXPECT_GT(ScheduledLearningRate(o, 49), 5e-6);
}

TEST(TrainingLog, WritesBothCsvLayouts) {
  ScopedTempDir dir;
  EpochRecord r;
  r.epoch = 1;
  r.learning_rate = 0.0005;
  r.train_loss = 0.228966123;
  r.validation_loss = std::nan("");
  r.seconds = 0.5;
  r.metrics = {{"val_cd_l1_x1000", std::nan("")}, {"val_cd_l2_x1000", 27.55341}};
  TrainingLogFormat capcm;
  capcm.validation_loss_column = false;
  capcm.seconds_last = true;
  capcm.precision = 6;
  capcm.nan_as_empty = true;
  TrainingLog capcm_log(dir.File("log.csv"), capcm);
  capcm_log.Append(r);
  EXPECT_EQ(ReadFileToString(dir.File("log.csv")),
            "epoch,learning_rate,train_loss,val_cd_l1_x1000,val_cd_l2_x1000,seconds\n"
            "1,0.0005,0.228966,,27.5534,0.5\n");
  TrainingLog align_log(dir.File("sem_log.csv"));
  align_log.Append(r);
  EXPECT_EQ(ReadFileToString(dir.File("sem_log.csv")),
            "epoch,learning_rate,train_loss,validation_loss,seconds,val_cd_l1_x1000,"
            "val_cd_l2_x1000\n1,0.0005,0.22896612,nan,0.5,nan,27.55341\n");
  TrainingLog reread(dir.File("sem_log.csv"));
  reread.LoadExisting(1);
  ASSERT_EQ(reread.records().size(), 1u);
  EXPECT_EQ(reread.records()[0].metrics[1].second, 27.55341);
}

}  // namespace
}  // namespace caoa
