// The one training loop of every network (torch-free header; the module and optimizer are only
// referred to): learning rate per epoch from the options' schedule, Progress with count / rate /
// ETA, validation, an atomic checkpoint (nn/checkpoint.h, with the epoch records) after every
// epoch, then the CSV log, and --resume from the checkpoint. Data-parallel over
// options.distributed ranks (nn/distributed.h): rank 0 resumes and broadcasts the weights and
// optimizer state (so a run resumes with any world size), validates and writes every file; the
// other ranks only train.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "caoa/nn/checkpoint.h"
#include "caoa/nn/training_log.h"
#include "caoa/util/progress.h"

namespace caoa {

// What the loop asks of a network.
struct TrainingHooks {
  // Runs one epoch (0-based) of optimisation steps and returns the mean training loss over all
  // ranks; advances the progress bar once per step. Each step takes this rank's part of a
  // global batch (parallel.Batches) and calls parallel.AverageGradients before the optimizer's
  // step (both leave a single process as it was).
  std::function<double(int epoch, DataParallel& parallel, Progress* progress)> train_epoch;
  // Validation loss and metrics, in evaluation mode without gradients (may be empty: the loss
  // is then NaN). Rank 0 only.
  std::function<void(EpochRecord* record)> validate;
  // After an epoch's record, before its checkpoint (e.g. CAPCM's weights.pt). Rank 0 only.
  std::function<void(const EpochRecord& record)> after_epoch;
  // After a checkpoint was resumed, with its epoch. Rank 0 only.
  std::function<void(int last_epoch)> resumed;
  size_t steps_per_epoch = 0;
};

// The files and identity of one training run.
struct TrainingRun {
  std::string name;             // Progress label ("sem", "capcm").
  std::string display_name;     // In log lines ("SEM", "CAPCM").
  std::string checkpoint_path;  // Empty: no checkpoint, no resume.
  std::string log_path;         // Empty: no CSV.
  TrainingLogFormat log_format;
  // Kind, options and (when set) seed of the network: written into the checkpoint and checked
  // when it is resumed.
  CheckpointHeader header;
  std::string other_options_advice = "use another output folder or --no-resume";
};

// <dir>/<name>.ckpt and <dir>/<name>_log.csv (SEM, OCAM, retrieval); no files for an empty dir.
TrainingRun NamedTrainingRun(const std::string& dir, const std::string& name,
                             const std::string& kind, const NetworkOptionValues& options);

struct TrainLoopResult {
  std::vector<EpochRecord> history;  // Every epoch so far, resumed ones included.
  int first_epoch_run = 1;           // 1-based; > 1 after a resume.
  CommunicationStats communication;  // Of the gradient all-reduces (zero with one process).
  double train_seconds = 0.0;        // In train_epoch, all epochs of this run.
  int64_t steps = 0;                 // steps_per_epoch x the epochs run.
};

TrainLoopResult RunTrainingLoop(const TrainLoopOptions& options, const TrainingRun& run,
                                torch::nn::Module& module, torch::optim::Optimizer& optimizer,
                                const TrainingHooks& hooks);

// The records as a checkpoint's history table and back.
CheckpointHistory HistoryOfRecords(const std::vector<EpochRecord>& records);
std::vector<EpochRecord> RecordsOfHistory(const CheckpointHistory& history);

}  // namespace caoa
