// CAPCM training: AdamW with the paper's step decay (x0.8 every 20 epochs, floor 5e-6) or cosine
// annealing, multi-level CD-L1 loss (coarse + fine, in the network's normalised frame; ODGNet:
// coarse + every upsampling stage + the orthogonality of its dictionaries), per-epoch
// validation CD-L1 / CD-L2 (x1000, in the dataset's frame), atomic checkpoints and --resume, on
// nn/'s training loop.
//
// Files in out_dir:
//   checkpoint.pt   model + optimizer + epoch + seed + history (atomically every epoch)
//   weights.pt      the latest network for inference (CapcmModel::Load)
//   log.csv         epoch, lr, train_loss, val_cd_l1_x1000, val_cd_l2_x1000, seconds
// The PNG learning curve is drawn above this layer from the records (on_epoch_end; `caoa train
// capcm` writes curve.png with pipeline/learning_curves.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "caoa/capcm/capcm_options.h"
#include "caoa/nn/training_log.h"

namespace caoa {

enum class LrSchedule { kStep, kCosine };

struct CapcmTrainOptions {
  std::string dataset_dir;  // DatasetReader::Open(dataset_dir, name) for each name.
  // One dataset name, or several separated by commas ("snindoor,s2c_train"): the train splits
  // of all of them are mixed, every batch drawn from one dataset in a seeded order per epoch, so
  // that an epoch sees every training sample once (the paper's SN-Indoor + S2C-C mix, where only
  // the S2C-Completion samples carry context).
  std::string dataset_name;
  std::string train_split = "train";
  std::string val_split = "test";  // "" skips validation.
  // Validation dataset (folder, name); empty: the first training dataset.
  std::string val_dataset_dir;
  std::string val_dataset_name;
  // Synthetic samples (ShapeNet frame, +Y up) are turned to +Z up with a random heading, the
  // scans' convention (LoaderOptions::synthetic_to_scan_axes).
  bool synthetic_to_scan_axes = true;
  std::string out_dir;
  CapcmNetworkOptions network;
  int epochs = 200;             // Paper: 200 epochs or until convergence.
  int batch_size = 8;           // Paper: 32 on a GPU; 8 suits the 2-core CPU.
  int target_points = 2048;     // Target samples per object for the loss.
  double learning_rate = 5e-4;  // Paper (AdamW).
  double weight_decay = 5e-4;
  // ODGNet: weight of the orthogonality constraint of every dictionary against the sum of the
  // CD-L1 levels (ODGNet: 1e3 x CD-L1 levels + 1e3 x mean squared Gram error, i.e. 1).
  double orthogonality_weight = 1.0;
  LrSchedule schedule = LrSchedule::kStep;
  int lr_step_epochs = 20;  // Paper: LambdaLR step 20, gamma 0.8, minimum 5e-6.
  double lr_gamma = 0.8;
  double min_learning_rate = 5e-6;  // Floor of both schedules.
  uint64_t seed = 1;                // Initial weights and the loader's order / resampling.
  bool resume = false;              // Continue from out_dir/checkpoint.pt when present.
  // Start a new run from these CAPCM weights (weights.pt of another run) instead of a random
  // initialisation: fine-tuning, e.g. on S2C-Completion after a run on SN-Indoor + S2C-C. The
  // network options must equal `network`. Ignored when a checkpoint is resumed.
  std::string init_weights;
  int threads = 0;                 // LibTorch intra-op threads (0 = all cores).
  DistributedOptions distributed;  // Data-parallel ranks (nn/distributed.h); 1 = one process.
  int max_batches_per_epoch = 0;   // 0 = the whole split (smaller for smoke runs).
  int max_val_samples = 0;         // 0 = the whole validation split.
  double log_interval_s = 10.0;    // Progress lines when not on a terminal.
  // After every epoch's files, with every record so far (metrics val_cd_l1_x1000 and
  // val_cd_l2_x1000; NaN without validation).
  EpochCallback on_epoch_end;
  void Check() const;  // Throws InputError.
};

struct CapcmEpochRecord {
  int epoch = 0;  // 1-based.
  double learning_rate = 0.0;
  double train_loss = 0.0;       // Mean multi-level CD-L1 (normalised frame).
  double val_cd_l1_x1000 = 0.0;  // NaN without validation.
  double val_cd_l2_x1000 = 0.0;
  double seconds = 0.0;
};

struct CapcmTrainResult {
  std::vector<CapcmEpochRecord> history;  // Every epoch so far (including resumed ones).
  std::string checkpoint_path;
  std::string weights_path;
  int first_epoch_run = 1;  // The first epoch this call trained (> 1 after a resume).
  int64_t peak_rss_kb = 0;  // getrusage(RUSAGE_SELF) after training.
};

// Learning rate of 1-based `epoch` under the options' schedule.
double CapcmLearningRate(const CapcmTrainOptions& options, int epoch);

// Trains (or resumes) and writes the files above. Throws InputError on bad options or data, and
// when a checkpoint to resume was written with other network options.
CapcmTrainResult TrainCapcm(const CapcmTrainOptions& options);

}  // namespace caoa
