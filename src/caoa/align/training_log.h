// Training conveniences shared by SEM, OCAM and retrieval (torch-free): the loop options, the
// cosine learning-rate schedule (LibTorch C++ has no CosineAnnealingLR) and the per-epoch log,
// kept as a CSV file and a PNG learning curve (both rewritten atomically after every epoch).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace caoa {

struct TrainLoopOptions {
  int epochs = 150;                 // The paper trains 150 epochs (or until convergence).
  int batch_size = 16;
  double learning_rate = 1e-4;      // AdamW initial rate (paper: 1e-4 for SEM and OCAM).
  double min_learning_rate = 1e-6;  // Cosine annealing floor (paper: 1e-6).
  double weight_decay = 1e-4;       // Paper: 1e-3 for SEM, 1e-4 for OCAM.
  // Folder for <name>.ckpt (model + options + optimizer + epoch), <name>_log.csv and
  // <name>_curve.png. Empty: nothing is written (tests).
  std::string output_dir;
  bool resume = true;       // Continue from <name>.ckpt when it exists.
  uint64_t seed = 1;        // Weights, batch order and augmentation.
  int num_threads = 0;      // LibTorch intra-op threads (0 = all cores).
  double log_interval_s = 10.0;
  void Check() const;       // Throws InputError.
};

// Cosine annealing from `initial` (epoch 0) towards `minimum` (after the last epoch).
double CosineLearningRate(double initial, double minimum, int epoch, int total_epochs);

struct EpochRecord {
  int epoch = 0;  // 1-based.
  double learning_rate = 0.0;
  double train_loss = 0.0;
  double validation_loss = 0.0;  // NaN without a validation set.
  double seconds = 0.0;
  std::vector<std::pair<std::string, double>> metrics;  // Validation metrics (same names each row).
};

class TrainingLog {
 public:
  // Empty paths disable the corresponding file.
  TrainingLog(std::string csv_path, std::string png_path, std::string title);
  // Reads rows of an existing CSV (resume); rows after `last_epoch` are dropped.
  void LoadExisting(int last_epoch);
  void Append(const EpochRecord& record);
  const std::vector<EpochRecord>& records() const { return records_; }

 private:
  void WriteFiles() const;

  std::string csv_path_, png_path_, title_;
  std::vector<EpochRecord> records_;
};

}  // namespace caoa
