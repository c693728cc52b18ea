// Training conveniences of every network (torch-free): the loop options, the learning-rate
// schedules (LibTorch C++ has no CosineAnnealingLR) and the per-epoch log, kept as a CSV file
// rewritten atomically after every epoch. Curves are drawn above this layer from the records
// (TrainLoopOptions::on_epoch_end; pipeline/learning_curves.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "caoa/nn/distributed.h"

namespace caoa {

struct EpochRecord {
  int epoch = 0;  // 1-based.
  double learning_rate = 0.0;
  double train_loss = 0.0;
  double validation_loss = 0.0;  // NaN without a validation set.
  double seconds = 0.0;
  std::vector<std::pair<std::string, double>> metrics;  // Validation metrics (same names each row).
};

using EpochCallback = std::function<void(const std::vector<EpochRecord>& history)>;

enum class LearningRateSchedule {
  kCosine,             // Towards the floor after the last epoch (SEM, OCAM, retrieval).
  kCosineToLastEpoch,  // Reaches the floor at the last epoch (CAPCM --lr-schedule cosine).
  kStep,               // x lr_gamma every lr_step_epochs, not below the floor (CAPCM's default).
};

struct TrainLoopOptions {
  int epochs = 150;  // The paper trains 150 epochs (or until convergence).
  int batch_size = 16;
  double learning_rate = 1e-4;      // AdamW initial rate (paper: 1e-4 for SEM and OCAM).
  double min_learning_rate = 1e-6;  // Cosine annealing floor (paper: 1e-6).
  double weight_decay = 1e-4;       // Paper: 1e-3 for SEM, 1e-4 for OCAM.
  LearningRateSchedule schedule = LearningRateSchedule::kCosine;
  int lr_step_epochs = 20;  // kStep only.
  double lr_gamma = 0.8;
  // Folder for <name>.ckpt (model + options + optimizer + epoch + history) and <name>_log.csv.
  // Empty: nothing is written (tests).
  std::string output_dir;
  bool resume = true;   // Continue from <name>.ckpt when it exists.
  uint64_t seed = 1;    // Weights, batch order and augmentation.
  int num_threads = 0;  // LibTorch intra-op threads (0 = all cores).
  double log_interval_s = 10.0;
  // Data-parallel ranks (nn/distributed.h): batch_size is the global batch, cut among them; rank
  // 0 alone validates and writes the checkpoint, the log and (on_epoch_end) the curves.
  DistributedOptions distributed;
  // Called after every epoch once its files are written, with every record so far (e.g. to
  // draw the learning curve).
  EpochCallback on_epoch_end;
  void Check() const;  // Throws InputError.
};

// Cosine annealing from `initial` (epoch 0) towards `minimum` (after the last epoch).
double CosineLearningRate(double initial, double minimum, int epoch, int total_epochs);
// The options' schedule at 0-based `epoch`.
double ScheduledLearningRate(const TrainLoopOptions& options, int epoch);

// How the CSV is laid out: the alignment networks' columns, or CAPCM's.
struct TrainingLogFormat {
  bool validation_loss_column = true;  // "validation_loss" after "train_loss".
  bool seconds_last = false;           // "seconds" after the metrics instead of before them.
  int precision = 8;                   // Significant digits.
  bool nan_as_empty = false;           // Missing values as empty cells instead of "nan".
};

class TrainingLog {
 public:
  // An empty path disables the file.
  explicit TrainingLog(std::string csv_path, TrainingLogFormat format = {});
  // Reads rows of an existing CSV (resume from a checkpoint without history); rows after
  // `last_epoch` are dropped.
  void LoadExisting(int last_epoch);
  void SetRecords(std::vector<EpochRecord> records) { records_ = std::move(records); }
  void Append(const EpochRecord& record);
  const std::vector<EpochRecord>& records() const { return records_; }
  std::string ToCsv() const;

 private:
  std::string csv_path_;
  TrainingLogFormat format_;
  std::vector<EpochRecord> records_;
};

}  // namespace caoa
