#include "caoa/nn/train_loop.h"

#include <torch/torch.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>

#include "caoa/nn/runtime.h"
#include "caoa/nn/tensor_util.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"

namespace caoa {
namespace {

constexpr const char* kFixedColumns[] = {"epoch", "learning_rate", "train_loss", "validation_loss",
                                         "seconds"};

// A new run over an old one: the old checkpoint must go before the new log is written, or a run
// killed in its first epoch would leave the old run's checkpoint to be resumed with the new log.
void RemoveOldCheckpoint(const std::string& path) {
  CAOA_CHECK_INPUT(std::remove(path.c_str()) == 0, path,
                   "cannot remove the old checkpoint: " << std::strerror(errno));
}

// Restores module, optimizer and records; returns the finished epochs.
int Resume(const TrainingRun& run, torch::nn::Module& module, torch::optim::Optimizer& optimizer,
           TrainingLog* log) {
  const std::string& path = run.checkpoint_path;
  const CheckpointHeader stored = ReadCheckpointHeader(path, run.header.kind);
  CheckSameOptions(path, stored, run.header.options, run.other_options_advice);
  CAOA_CHECK_INPUT(!run.header.seed || stored.seed == run.header.seed, path,
                   "checkpoint was written with another --seed");
  LoadCheckpoint(path, run.header.kind, module, &optimizer);
  if (stored.history.columns.empty()) {
    log->LoadExisting(stored.epoch);  // Checkpoints of the legacy align layout keep no history.
  } else {
    log->SetRecords(RecordsOfHistory(stored.history));
  }
  LOG(INFO) << "resuming " << run.display_name << " training after epoch " << stored.epoch
            << ": resumed from " << path;
  return stored.epoch;
}

EpochRecord RunEpoch(const TrainLoopOptions& options, const TrainingRun& run, int epoch,
                     torch::nn::Module& module, torch::optim::Optimizer& optimizer,
                     const TrainingHooks& hooks, DataParallel& parallel, double* train_seconds) {
  const auto start = std::chrono::steady_clock::now();
  EpochRecord record;
  record.epoch = epoch + 1;
  record.learning_rate = ScheduledLearningRate(options, epoch);
  SetLearningRate(&optimizer, record.learning_rate);
  module.train();
  {
    Progress progress(StrCat(run.name, " epoch ", epoch + 1, "/", options.epochs),
                      hooks.steps_per_epoch, options.log_interval_s);
    record.train_loss = hooks.train_epoch(epoch, parallel, &progress);
    progress.Finish(StrCat("loss ", record.train_loss, " lr ", record.learning_rate));
  }
  *train_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  record.validation_loss = std::numeric_limits<double>::quiet_NaN();
  if (hooks.validate && parallel.is_main()) {
    module.eval();
    torch::NoGradGuard no_grad;
    hooks.validate(&record);
    module.train();
  }
  record.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return record;
}

// Rank 0's finished epochs to every rank.
int BroadcastEpoch(DataParallel& parallel, int epoch) {
  std::string bytes = std::to_string(epoch);
  parallel.BroadcastBytes(&bytes);
  return std::stoi(bytes);
}

}  // namespace

TrainingRun NamedTrainingRun(const std::string& dir, const std::string& name,
                             const std::string& kind, const NetworkOptionValues& options) {
  TrainingRun run;
  run.name = name;
  run.display_name = name;
  if (!dir.empty()) {
    run.checkpoint_path = JoinPaths(dir, name + ".ckpt");
    run.log_path = JoinPaths(dir, name + "_log.csv");
  }
  run.header.kind = kind;
  run.header.options = options;
  return run;
}

TrainLoopResult RunTrainingLoop(const TrainLoopOptions& options, const TrainingRun& run,
                                torch::nn::Module& module, torch::optim::Optimizer& optimizer,
                                const TrainingHooks& hooks) {
  options.Check();
  ConfigureTorchThreads(options.num_threads);
  DataParallel parallel(options.distributed);
  const bool main = parallel.is_main();
  // Rank 0's progress stands for all.
  if (!main) Progress::SetEnabled(false);
  // The commands probe the folder before they read any data; probing again here covers the callers
  // that do not (an unwritable folder fails now rather than at the first checkpoint).
  if (main && !options.output_dir.empty()) EnsureWritableFolder(options.output_dir);
  TrainingLog log(main ? run.log_path : std::string(), run.log_format);
  const std::string checkpoint = main ? run.checkpoint_path : std::string();
  const bool has_checkpoint = !checkpoint.empty() && FileExists(checkpoint);
  int first_epoch = 0;
  if (has_checkpoint && options.resume) {
    first_epoch = Resume(run, module, optimizer, &log);
    if (hooks.resumed) hooks.resumed(first_epoch);
  } else if (has_checkpoint) {
    RemoveOldCheckpoint(checkpoint);
  }
  if (parallel.enabled()) {
    first_epoch = BroadcastEpoch(parallel, first_epoch);
    if (first_epoch > 0) {
      parallel.BroadcastTrainingState(module, optimizer);
    } else {
      parallel.BroadcastModule(module);
    }
  }
  CheckpointHeader header = run.header;
  TrainLoopResult result;
  for (int epoch = first_epoch; epoch < options.epochs; ++epoch) {
    const EpochRecord record =
        RunEpoch(options, run, epoch, module, optimizer, hooks, parallel, &result.train_seconds);
    result.steps += static_cast<int64_t>(hooks.steps_per_epoch);
    if (!main) continue;
    if (hooks.after_epoch) hooks.after_epoch(record);
    std::vector<EpochRecord> records = log.records();
    records.push_back(record);
    if (!checkpoint.empty()) {
      header.epoch = epoch + 1;
      header.history = HistoryOfRecords(records);
      SaveCheckpoint(checkpoint, header, module, &optimizer);
    }
    // The log after the checkpoint: it is never ahead of what a resume continues from.
    log.Append(record);
    if (options.on_epoch_end) options.on_epoch_end(log.records());
  }
  module.eval();
  result.history = log.records();
  result.first_epoch_run = first_epoch + 1;
  result.communication = parallel.stats();
  if (main && result.steps > 0) {
    // The figures of docs/distributed.md.
    const CommunicationStats& c = result.communication;
    LOG(INFO) << run.display_name << " training, " << parallel.world_size()
              << " process(es): " << result.steps << " steps in " << result.train_seconds << " s ("
              << result.steps / result.train_seconds << " steps/s); gradient all-reduce "
              << c.seconds << " s (" << 100.0 * c.seconds / result.train_seconds
              << "% of the training time), "
              << (c.gradient_reductions > 0 ? c.bytes_reduced / c.gradient_reductions : 0)
              << " bytes per step in "
              << (c.gradient_reductions > 0 ? c.buckets / c.gradient_reductions : 0)
              << " bucket(s)";
  }
  return result;
}

CheckpointHistory HistoryOfRecords(const std::vector<EpochRecord>& records) {
  CheckpointHistory history;
  history.columns.assign(std::begin(kFixedColumns), std::end(kFixedColumns));
  if (!records.empty()) {
    for (const auto& metric : records.front().metrics) history.columns.push_back(metric.first);
  }
  for (const EpochRecord& r : records) {
    std::vector<double> row = {static_cast<double>(r.epoch), r.learning_rate, r.train_loss,
                               r.validation_loss, r.seconds};
    for (const auto& metric : r.metrics) row.push_back(metric.second);
    history.rows.push_back(row);
  }
  return history;
}

std::vector<EpochRecord> RecordsOfHistory(const CheckpointHistory& history) {
  std::vector<EpochRecord> records;
  for (const std::vector<double>& row : history.rows) {
    EpochRecord r;
    r.validation_loss = std::numeric_limits<double>::quiet_NaN();
    for (size_t c = 0; c < history.columns.size() && c < row.size(); ++c) {
      const std::string& column = history.columns[c];
      if (column == "epoch") {
        r.epoch = static_cast<int>(row[c]);
      } else if (column == "learning_rate") {
        r.learning_rate = row[c];
      } else if (column == "train_loss") {
        r.train_loss = row[c];
      } else if (column == "validation_loss") {
        r.validation_loss = row[c];
      } else if (column == "seconds") {
        r.seconds = row[c];
      } else {
        r.metrics.emplace_back(column, row[c]);
      }
    }
    records.push_back(r);
  }
  return records;
}

}  // namespace caoa
