#include "caoa/capcm/train.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "caoa/capcm/model_internal.h"
#include "caoa/dataset/storage.h"
#include "caoa/nn/point_ops.h"
#include "caoa/nn/runtime.h"
#include "caoa/nn/train_loop.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/shuffle.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

struct ValidationMetrics {
  double cd_l1_x1000 = std::numeric_limits<double>::quiet_NaN();
  double cd_l2_x1000 = std::numeric_limits<double>::quiet_NaN();
};

// Copies a loader buffer into a tensor of the given shape.
torch::Tensor ToTensor(const std::vector<float>& data, int64_t batch, int64_t rows,
                       int64_t channels) {
  CAOA_CHECK_EQ(static_cast<int64_t>(data.size()), batch * rows * channels);
  return torch::from_blob(const_cast<float*>(data.data()), {batch, rows, channels}, torch::kFloat)
      .clone();
}

LoaderOptions MakeLoaderOptions(const CapcmTrainOptions& options, const std::string& split,
                                bool shuffle) {
  LoaderOptions loader;
  loader.batch_size = options.batch_size;
  loader.object_points = options.network.object_points;
  loader.context_points = options.network.context_points;
  loader.target_points = options.target_points;
  loader.split = split;
  loader.shuffle = shuffle;
  loader.drop_last = false;
  // Float precision: scan-frame coordinates are metres from the room corner; the network
  // normalises per sample anyway.
  loader.center_on_object = true;
  loader.synthetic_to_scan_axes = options.synthetic_to_scan_axes;
  loader.seed = options.seed;
  loader.prefetch_batches = 2;
  return loader;
}

// The batches of several datasets' train splits in one epoch: every loader's batches, in an order
// shuffled per epoch (seeded); each batch comes from one dataset.
class MixedBatches {
 public:
  MixedBatches(std::vector<std::unique_ptr<BatchLoader>> loaders, uint64_t seed)
      : loaders_(std::move(loaders)), seed_(seed) {}

  size_t batches_per_epoch() const {
    size_t total = 0;
    for (const auto& loader : loaders_) total += loader->batches_per_epoch();
    return total;
  }

  void StartEpoch(int epoch) {
    order_.clear();
    for (size_t i = 0; i < loaders_.size(); ++i) {
      loaders_[i]->StartEpoch(epoch);
      order_.insert(order_.end(), loaders_[i]->batches_per_epoch(), i);
    }
    Rng rng(DeriveSeed(seed_, "capcm-mix", static_cast<uint64_t>(epoch)));
    Shuffle(&order_, &rng);
    next_ = 0;
  }

  bool Next(Batch* batch) {
    while (next_ < order_.size()) {
      if (loaders_[order_[next_++]]->Next(batch)) return true;
    }
    return false;
  }

 private:
  std::vector<std::unique_ptr<BatchLoader>> loaders_;
  uint64_t seed_;
  std::vector<size_t> order_;  // Loader of each batch of this epoch.
  size_t next_ = 0;
};

// "a,b" -> {"a", "b"}; empty names (",," or a trailing comma) are dropped.
std::vector<std::string> DatasetNames(const std::string& names) {
  std::vector<std::string> result;
  for (const std::string& name : Split(names, ',')) {
    if (!Trim(name).empty()) result.push_back(Trim(name));
  }
  return result;
}

}  // namespace

torch::Tensor CapcmLoss(const CapcmOutput& output, const torch::Tensor& targets,
                        double orthogonality_weight) {
  const torch::Tensor normalised_targets = output.Normalize(targets);
  torch::Tensor loss = ChamferL1Loss(output.coarse, normalised_targets);
  for (const torch::Tensor& level : output.intermediate) {
    loss = loss + ChamferL1Loss(level, normalised_targets);
  }
  loss = loss + ChamferL1Loss(output.fine, normalised_targets);
  for (const torch::Tensor& dictionary : output.dictionaries) {
    loss = loss + orthogonality_weight * OrthogonalityLoss(dictionary);
  }
  return loss;
}

namespace {

size_t BatchesPerEpoch(const CapcmTrainOptions& options, const MixedBatches& loader) {
  size_t num_batches = loader.batches_per_epoch();
  if (options.max_batches_per_epoch > 0) {
    num_batches = std::min<size_t>(num_batches, options.max_batches_per_epoch);
  }
  return num_batches;
}

// Rows [begin, end) of `batch` (this rank's part of a global batch).
void KeepRows(size_t begin, size_t end, Batch* batch) {
  const auto keep = [&](std::vector<float>* values, size_t row) {
    values->assign(values->begin() + begin * row, values->begin() + end * row);
  };
  keep(&batch->inputs, static_cast<size_t>(batch->input_points) * 4);
  keep(&batch->targets, static_cast<size_t>(batch->target_points) * 3);
  keep(&batch->centers, 3);
  batch->indices.assign(batch->indices.begin() + begin, batch->indices.begin() + end);
  batch->size = static_cast<int>(end - begin);
}

// One epoch (1-based `epoch`: the loaders' seeds depend on it); returns the mean loss over the
// batches (of all ranks). Every rank reads each global batch and keeps its part of the rows.
double TrainEpoch(const CapcmTrainOptions& options, int epoch, CapcmNet net,
                  torch::optim::AdamW* optimizer, MixedBatches* loader, DataParallel& parallel,
                  Progress* progress) {
  net->train();
  const size_t num_batches = BatchesPerEpoch(options, *loader);
  loader->StartEpoch(epoch);
  Batch batch;
  double loss_sum = 0.0;
  size_t done = 0;
  while (done < num_batches && loader->Next(&batch)) {
    const size_t global_size = static_cast<size_t>(batch.size);
    const BatchShard shard =
        ShardBatches(global_size, global_size, parallel.rank(), parallel.world_size()).front();
    if (parallel.enabled()) KeepRows(shard.local_begin, shard.local_end, &batch);
    optimizer->zero_grad();
    double value = 0.0;
    if (batch.size > 0) {
      const torch::Tensor inputs = ToTensor(batch.inputs, batch.size, batch.input_points, 4);
      const torch::Tensor targets = ToTensor(batch.targets, batch.size, batch.target_points, 3);
      const torch::Tensor loss =
          CapcmLoss(net->forward(inputs), targets, options.orthogonality_weight);
      loss.backward();
      value = loss.item<double>();
      CAOA_CHECK(std::isfinite(value))
          << "CAPCM training diverged: loss " << value << " in epoch " << epoch;
    }
    parallel.AverageGradients(*net, shard.local_size(), global_size);
    optimizer->step();
    // The batch's loss: the mean of the parts' means, weighted by their rows.
    loss_sum +=
        parallel.enabled() ? parallel.Sum({value * shard.local_size() / global_size})[0] : value;
    ++done;
    progress->Advance(1, StrCat("loss ", value));
  }
  CAOA_CHECK(done > 0) << "CAPCM training: split '" << options.train_split << "' gave no batch";
  return loss_sum / static_cast<double>(done);
}

ValidationMetrics Validate(const CapcmTrainOptions& options, CapcmNet net, BatchLoader* loader) {
  ValidationMetrics metrics;
  if (loader == nullptr) return metrics;
  torch::NoGradGuard no_grad;
  net->eval();
  loader->StartEpoch(0);  // The same resampled inputs every epoch.
  Batch batch;
  double l1_sum = 0.0, l2_sum = 0.0;
  int64_t count = 0;
  while ((options.max_val_samples <= 0 || count < options.max_val_samples) &&
         loader->Next(&batch)) {
    const torch::Tensor inputs = ToTensor(batch.inputs, batch.size, batch.input_points, 4);
    const torch::Tensor targets = ToTensor(batch.targets, batch.size, batch.target_points, 3);
    const torch::Tensor completed = net->forward(inputs).FineInInputFrame();
    l1_sum += ChamferL1PerSample(completed, targets).sum().item<double>();
    l2_sum += ChamferL2PerSample(completed, targets).sum().item<double>();
    count += batch.size;
  }
  net->train();
  if (count == 0) return metrics;
  metrics.cd_l1_x1000 = 1000.0 * l1_sum / count;
  metrics.cd_l2_x1000 = 1000.0 * l2_sum / count;
  return metrics;
}

TrainLoopOptions LoopOptions(const CapcmTrainOptions& o) {
  TrainLoopOptions loop;
  loop.epochs = o.epochs;
  loop.batch_size = o.batch_size;
  loop.learning_rate = o.learning_rate;
  loop.min_learning_rate = o.min_learning_rate;
  loop.weight_decay = o.weight_decay;
  loop.schedule = o.schedule == LrSchedule::kStep ? LearningRateSchedule::kStep
                                                  : LearningRateSchedule::kCosineToLastEpoch;
  loop.lr_step_epochs = o.lr_step_epochs;
  loop.lr_gamma = o.lr_gamma;
  loop.output_dir = o.out_dir;
  loop.resume = o.resume;
  loop.seed = o.seed;
  loop.num_threads = o.threads;
  loop.log_interval_s = o.log_interval_s;
  loop.on_epoch_end = o.on_epoch_end;
  loop.distributed = o.distributed;
  return loop;
}

// checkpoint.pt and log.csv (epoch, learning_rate, train_loss, val_cd_l1_x1000, val_cd_l2_x1000,
// seconds; empty validation cells without validation) in out_dir, the seed checked on resume.
TrainingRun CapcmTrainingRun(const CapcmTrainOptions& options, const std::string& checkpoint) {
  TrainingRun run;
  run.name = "capcm";
  run.display_name = "CAPCM";
  run.checkpoint_path = checkpoint;
  run.log_path = JoinPaths(options.out_dir, "log.csv");
  run.log_format.validation_loss_column = false;
  run.log_format.seconds_last = true;
  run.log_format.precision = 6;
  run.log_format.nan_as_empty = true;
  run.header.kind = kCapcmKind;
  run.header.options = CapcmOptionValues(options.network);
  run.header.seed = options.seed;
  run.other_options_advice = "use another --out";
  return run;
}

constexpr char kValL1[] = "val_cd_l1_x1000";
constexpr char kValL2[] = "val_cd_l2_x1000";

CapcmEpochRecord CapcmRecord(const EpochRecord& r) {
  CapcmEpochRecord c;
  c.epoch = r.epoch;
  c.learning_rate = r.learning_rate;
  c.train_loss = r.train_loss;
  c.val_cd_l1_x1000 = c.val_cd_l2_x1000 = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [name, value] : r.metrics) {
    if (name == kValL1) c.val_cd_l1_x1000 = value;
    if (name == kValL2) c.val_cd_l2_x1000 = value;
  }
  c.seconds = r.seconds;
  return c;
}

int64_t PeakRssKb() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;  // Kilobytes on Linux.
}

}  // namespace

void CapcmTrainOptions::Check() const {
  CAOA_CHECK_INPUT(!dataset_dir.empty() && !DatasetNames(dataset_name).empty(), "--data",
                   "dataset folder and name are required");
  CAOA_CHECK_INPUT(!out_dir.empty(), "--out", "required");
  network.Check();
  CAOA_CHECK_INPUT(epochs >= 1, "--epochs", "must be >= 1, got " << epochs);
  CAOA_CHECK_INPUT(batch_size >= 1, "--batch-size", "must be >= 1, got " << batch_size);
  CAOA_CHECK_INPUT(target_points >= 1, "--target-points", "must be >= 1");
  CAOA_CHECK_INPUT(
      learning_rate > 0 && min_learning_rate >= 0 && min_learning_rate <= learning_rate, "--lr",
      "need 0 <= min_learning_rate <= learning_rate, 0 < learning_rate");
  CAOA_CHECK_INPUT(weight_decay >= 0, "--weight-decay", "must be >= 0");
  CAOA_CHECK_INPUT(orthogonality_weight >= 0, "--orthogonality-weight", "must be >= 0");
  CAOA_CHECK_INPUT(lr_step_epochs >= 1 && lr_gamma > 0 && lr_gamma <= 1, "--lr-step",
                   "need lr_step_epochs >= 1 and 0 < lr_gamma <= 1");
  CAOA_CHECK_INPUT(max_batches_per_epoch >= 0 && max_val_samples >= 0, "--max-batches",
                   "must be >= 0");
  distributed.Check();
}

double CapcmLearningRate(const CapcmTrainOptions& options, int epoch) {
  return ScheduledLearningRate(LoopOptions(options), std::max(0, epoch - 1));
}

CapcmTrainResult TrainCapcm(const CapcmTrainOptions& options) {
  options.Check();
  ConfigureTorchThreads(options.threads);
  // Before any work: an unwritable --out fails at once (rank 0 alone writes there).
  if (options.distributed.is_main()) EnsureWritableFolder(options.out_dir);
  std::vector<DatasetReader> readers;
  for (const std::string& name : DatasetNames(options.dataset_name)) {
    readers.push_back(DatasetReader::Open(options.dataset_dir, name));
    CAOA_CHECK_INPUT(!readers.back().IndicesOfSplit(options.train_split).empty(),
                     readers.back().shards().front().manifest_path,
                     "no samples in split '" << options.train_split << "'");
  }
  std::optional<DatasetReader> separate_val_reader;
  if (!options.val_dataset_name.empty()) {
    separate_val_reader = DatasetReader::Open(
        options.val_dataset_dir.empty() ? options.dataset_dir : options.val_dataset_dir,
        options.val_dataset_name);
  }
  const DatasetReader& val_reader = separate_val_reader ? *separate_val_reader : readers.front();

  CapcmTrainResult result;
  result.checkpoint_path = JoinPaths(options.out_dir, "checkpoint.pt");
  result.weights_path = JoinPaths(options.out_dir, "weights.pt");
  CapcmModel model = CapcmModel::Create(options.network, options.seed);
  const bool resuming = options.resume && FileExists(result.checkpoint_path);
  if (!options.init_weights.empty() && !resuming) {
    model = CapcmModel::Load(options.init_weights);
    CAOA_CHECK_INPUT(SameNetworkOptions(model.options(), options.network), options.init_weights,
                     "weights were written with other network options (--decoder, "
                     "--object-points, --context-points) than this run's");
    LOG(INFO) << "initialised CAPCM from " << options.init_weights;
  }
  CapcmNet net = model.impl().net;
  torch::optim::AdamW optimizer(
      net->parameters(),
      torch::optim::AdamWOptions(options.learning_rate).weight_decay(options.weight_decay));

  std::vector<std::unique_ptr<BatchLoader>> train_loaders;
  for (const DatasetReader& reader : readers) {
    train_loaders.push_back(std::make_unique<BatchLoader>(
        &reader, MakeLoaderOptions(options, options.train_split, /*shuffle=*/true)));
  }
  MixedBatches train_loader(std::move(train_loaders), options.seed);
  std::unique_ptr<BatchLoader> val_loader;
  if (!options.val_split.empty() && !val_reader.IndicesOfSplit(options.val_split).empty()) {
    val_loader = std::make_unique<BatchLoader>(
        &val_reader, MakeLoaderOptions(options, options.val_split, /*shuffle=*/false));
  } else if (!options.val_split.empty()) {
    LOG(WARNING) << val_reader.shards().front().manifest_path << ": no test samples in split '"
                 << options.val_split << "': not evaluated (validation CD-L1 left empty)";
  }
  TrainingHooks hooks;
  hooks.steps_per_epoch = BatchesPerEpoch(options, train_loader);
  hooks.train_epoch = [&](int epoch, DataParallel& parallel, Progress* progress) {
    return TrainEpoch(options, epoch + 1, net, &optimizer, &train_loader, parallel, progress);
  };
  hooks.validate = [&](EpochRecord* record) {
    const ValidationMetrics metrics = Validate(options, net, val_loader.get());
    record->metrics = {{kValL1, metrics.cd_l1_x1000}, {kValL2, metrics.cd_l2_x1000}};
  };
  // Weights before the checkpoint: a crash between the two leaves a checkpoint one epoch behind,
  // never ahead.
  hooks.after_epoch = [&](const EpochRecord& r) {
    LOG(INFO) << "CAPCM epoch " << r.epoch << "/" << options.epochs << ": lr " << r.learning_rate
              << ", train loss " << r.train_loss << ", "
              << (val_loader == nullptr ? std::string("val not evaluated")
                                        : StrCat("val CD-L1 x1000 ", r.metrics[0].second,
                                                 ", CD-L2 x1000 ", r.metrics[1].second))
              << " (" << r.seconds << " s)";
    model.Save(result.weights_path);
  };
  // A run killed between the two writes of its last epoch has a checkpoint one epoch behind its
  // weights, or a fresh run's weights over an old checkpoint: the checkpoint is the truth.
  hooks.resumed = [&](int last_epoch) {
    if (last_epoch >= options.epochs) model.Save(result.weights_path);
  };
  const TrainLoopResult loop =
      RunTrainingLoop(LoopOptions(options), CapcmTrainingRun(options, result.checkpoint_path), *net,
                      optimizer, hooks);
  for (const EpochRecord& r : loop.history) result.history.push_back(CapcmRecord(r));
  result.first_epoch_run = loop.first_epoch_run;
  result.peak_rss_kb = PeakRssKb();
  return result;
}

}  // namespace caoa
