#include "caoa/capcm/train.h"

#include <sys/resource.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "caoa/capcm/model_internal.h"
#include "caoa/capcm/point_ops.h"
#include "caoa/dataset/storage.h"
#include "caoa/nn/runtime.h"
#include "caoa/render/plot.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/shuffle.h"
#include "caoa/util/string.h"
#include "caoa/util/timer.h"

namespace caoa {
namespace {

constexpr int64_t kCheckpointFormatVersion = 1;
constexpr int kHistoryColumns = 6;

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

void SetLearningRate(torch::optim::AdamW* optimizer, double learning_rate) {
  for (torch::optim::OptimizerParamGroup& group : optimizer->param_groups()) {
    static_cast<torch::optim::AdamWOptions&>(group.options()).lr(learning_rate);
  }
}

// The multi-level CD-L1 loss: coarse and fine against the target, in the normalised frame.
torch::Tensor CompletionLoss(const CapcmOutput& output, const torch::Tensor& targets) {
  const torch::Tensor normalised_targets = output.Normalize(targets);
  return ChamferL1Loss(output.coarse, normalised_targets) +
         ChamferL1Loss(output.fine, normalised_targets);
}

double TrainEpoch(const CapcmTrainOptions& options, int epoch, CapcmNet net,
                  torch::optim::AdamW* optimizer, MixedBatches* loader) {
  net->train();
  size_t num_batches = loader->batches_per_epoch();
  if (options.max_batches_per_epoch > 0) {
    num_batches = std::min<size_t>(num_batches, options.max_batches_per_epoch);
  }
  Progress progress(StrCat("capcm epoch ", epoch, "/", options.epochs), num_batches,
                    options.log_interval_s);
  loader->StartEpoch(epoch);
  Batch batch;
  double loss_sum = 0.0;
  size_t done = 0;
  while (done < num_batches && loader->Next(&batch)) {
    const torch::Tensor inputs = ToTensor(batch.inputs, batch.size, batch.input_points, 4);
    const torch::Tensor targets = ToTensor(batch.targets, batch.size, batch.target_points, 3);
    optimizer->zero_grad();
    const torch::Tensor loss = CompletionLoss(net->forward(inputs), targets);
    loss.backward();
    optimizer->step();
    const double value = loss.item<double>();
    CAOA_CHECK(std::isfinite(value))
        << "CAPCM training diverged: loss " << value << " in epoch " << epoch;
    loss_sum += value;
    ++done;
    progress.Advance(1, StrCat("loss ", value));
  }
  CAOA_CHECK(done > 0) << "CAPCM training: split '" << options.train_split << "' gave no batch";
  const double mean = loss_sum / static_cast<double>(done);
  progress.Finish(StrCat("mean loss ", mean));
  return mean;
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

torch::Tensor HistoryToTensor(const std::vector<CapcmEpochRecord>& history) {
  torch::Tensor table =
      torch::zeros({static_cast<int64_t>(history.size()), kHistoryColumns}, torch::kDouble);
  auto rows = table.accessor<double, 2>();
  for (size_t i = 0; i < history.size(); ++i) {
    const CapcmEpochRecord& r = history[i];
    const double values[kHistoryColumns] = {static_cast<double>(r.epoch),
                                            r.learning_rate,
                                            r.train_loss,
                                            r.val_cd_l1_x1000,
                                            r.val_cd_l2_x1000,
                                            r.seconds};
    for (int c = 0; c < kHistoryColumns; ++c) rows[i][c] = values[c];
  }
  return table;
}

std::vector<CapcmEpochRecord> HistoryFromTensor(const torch::Tensor& table) {
  std::vector<CapcmEpochRecord> history;
  if (table.numel() == 0) return history;
  const torch::Tensor contiguous = table.to(torch::kDouble).contiguous();
  auto rows = contiguous.accessor<double, 2>();
  for (int64_t i = 0; i < contiguous.size(0); ++i) {
    CapcmEpochRecord r;
    r.epoch = static_cast<int>(rows[i][0]);
    r.learning_rate = rows[i][1];
    r.train_loss = rows[i][2];
    r.val_cd_l1_x1000 = rows[i][3];
    r.val_cd_l2_x1000 = rows[i][4];
    r.seconds = rows[i][5];
    history.push_back(r);
  }
  return history;
}

void SaveCheckpoint(const std::string& path, const CapcmTrainOptions& options, CapcmNet net,
                    torch::optim::AdamW* optimizer, int epoch,
                    const std::vector<CapcmEpochRecord>& history) {
  torch::serialize::OutputArchive archive;
  archive.write("capcm_checkpoint_version", c10::IValue(kCheckpointFormatVersion));
  WriteNetworkOptions(options.network, &archive);
  archive.write("epoch", c10::IValue(static_cast<int64_t>(epoch)));
  archive.write("seed", c10::IValue(static_cast<int64_t>(options.seed)));
  archive.write("history", HistoryToTensor(history), /*is_buffer=*/true);
  torch::serialize::OutputArchive net_archive, optimizer_archive;
  net->save(net_archive);
  optimizer->save(optimizer_archive);
  archive.write("net", net_archive);
  archive.write("optimizer", optimizer_archive);
  SaveArchiveAtomic(&archive, path);
}

// Restores net, optimizer and history; returns the last finished epoch.
int LoadCheckpoint(const std::string& path, const CapcmTrainOptions& options, CapcmNet net,
                   torch::optim::AdamW* optimizer, std::vector<CapcmEpochRecord>* history) {
  torch::serialize::InputArchive archive;
  LoadArchive(path, &archive);
  c10::IValue version, epoch, seed;
  CAOA_CHECK_INPUT(archive.try_read("capcm_checkpoint_version", version) && version.isInt() &&
                       version.toInt() == kCheckpointFormatVersion,
                   path, "not a CAPCM checkpoint (version " << kCheckpointFormatVersion << ")");
  CAOA_CHECK_INPUT(SameNetworkOptions(ReadNetworkOptions(&archive, path), options.network), path,
                   "checkpoint was written with other network options; use another --out");
  CAOA_CHECK_INPUT(archive.try_read("epoch", epoch) && epoch.isInt(), path, "no epoch");
  CAOA_CHECK_INPUT(archive.try_read("seed", seed) && seed.isInt() &&
                       static_cast<uint64_t>(seed.toInt()) == options.seed,
                   path, "checkpoint was written with another --seed");
  torch::Tensor table;
  try {
    archive.read("history", table, /*is_buffer=*/true);
    torch::serialize::InputArchive net_archive, optimizer_archive;
    archive.read("net", net_archive);
    archive.read("optimizer", optimizer_archive);
    net->load(net_archive);
    optimizer->load(optimizer_archive);
  } catch (const c10::Error& error) {
    throw InputError(path, std::string("bad CAPCM checkpoint: ") + error.what_without_backtrace());
  }
  *history = HistoryFromTensor(table);
  return static_cast<int>(epoch.toInt());
}

void WriteLogAndCurve(const std::string& out_dir, const std::vector<CapcmEpochRecord>& history) {
  std::ostringstream csv;
  csv << "epoch,learning_rate,train_loss,val_cd_l1_x1000,val_cd_l2_x1000,seconds\n";
  LineChart chart;
  chart.title = "CAPCM training";
  chart.x_label = "epoch";
  chart.y_label = "CD-L1";
  chart.log_y = true;
  std::vector<double> epochs, train, val;
  // Without validation (no test samples) the validation columns stay empty, not "nan".
  const auto value_or_empty = [](double value) {
    return std::isnan(value) ? std::string() : StrCat(value);
  };
  for (const CapcmEpochRecord& r : history) {
    csv << r.epoch << "," << r.learning_rate << "," << r.train_loss << ","
        << value_or_empty(r.val_cd_l1_x1000) << "," << value_or_empty(r.val_cd_l2_x1000) << ","
        << r.seconds << "\n";
    epochs.push_back(r.epoch);
    train.push_back(r.train_loss);
    val.push_back(r.val_cd_l1_x1000 / 1000.0);
  }
  WriteFileAtomic(JoinPaths(out_dir, "log.csv"), csv.str());
  chart.AddSeries("train loss (coarse + fine CD-L1, normalised)", epochs, train);
  if (!history.empty() && !std::isnan(history.back().val_cd_l1_x1000)) {
    chart.AddSeries("validation CD-L1 (dataset units)", epochs, val);
  }
  WritePng(JoinPaths(out_dir, "curve.png"), chart.Render());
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
  CAOA_CHECK_INPUT(lr_step_epochs >= 1 && lr_gamma > 0 && lr_gamma <= 1, "--lr-step",
                   "need lr_step_epochs >= 1 and 0 < lr_gamma <= 1");
  CAOA_CHECK_INPUT(max_batches_per_epoch >= 0 && max_val_samples >= 0, "--max-batches",
                   "must be >= 0");
}

double CapcmLearningRate(const CapcmTrainOptions& options, int epoch) {
  const int elapsed = std::max(0, epoch - 1);
  double rate;
  if (options.schedule == LrSchedule::kStep) {
    rate = options.learning_rate * std::pow(options.lr_gamma, elapsed / options.lr_step_epochs);
  } else {
    const double progress = static_cast<double>(elapsed) / std::max(1, options.epochs - 1);
    rate = options.min_learning_rate + 0.5 * (options.learning_rate - options.min_learning_rate) *
                                           (1.0 + std::cos(M_PI * std::min(1.0, progress)));
  }
  return std::max(rate, options.min_learning_rate);
}

CapcmTrainResult TrainCapcm(const CapcmTrainOptions& options) {
  options.Check();
  ConfigureTorchThreads(options.threads);
  EnsureWritableFolder(options.out_dir);  // Before any work: an unwritable --out fails at once.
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

  int last_epoch = 0;
  if (resuming) {
    last_epoch = LoadCheckpoint(result.checkpoint_path, options, net, &optimizer, &result.history);
    LOG(INFO) << "resuming CAPCM training after epoch " << last_epoch << " from "
              << result.checkpoint_path;
    // A run killed between the two writes of its last epoch has a checkpoint one epoch behind its
    // weights, or a fresh run's weights over an old checkpoint: the checkpoint is the truth.
    if (last_epoch >= options.epochs) model.Save(result.weights_path);
  } else if (FileExists(result.checkpoint_path)) {
    // A new run over an old one: the old checkpoint must not be resumed after a kill of this run
    // (its weights.pt would be this run's and its history the old run's).
    CAOA_CHECK_INPUT(std::remove(result.checkpoint_path.c_str()) == 0, result.checkpoint_path,
                     "cannot remove the old checkpoint: " << std::strerror(errno));
  }
  result.first_epoch_run = last_epoch + 1;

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
  for (int epoch = last_epoch + 1; epoch <= options.epochs; ++epoch) {
    Timer timer;
    CapcmEpochRecord record;
    record.epoch = epoch;
    record.learning_rate = CapcmLearningRate(options, epoch);
    SetLearningRate(&optimizer, record.learning_rate);
    record.train_loss = TrainEpoch(options, epoch, net, &optimizer, &train_loader);
    const ValidationMetrics metrics = Validate(options, net, val_loader.get());
    record.val_cd_l1_x1000 = metrics.cd_l1_x1000;
    record.val_cd_l2_x1000 = metrics.cd_l2_x1000;
    record.seconds = timer.ElapsedSeconds();
    result.history.push_back(record);
    LOG(INFO) << "CAPCM epoch " << epoch << "/" << options.epochs << ": lr " << record.learning_rate
              << ", train loss " << record.train_loss << ", "
              << (val_loader == nullptr ? std::string("val not evaluated")
                                        : StrCat("val CD-L1 x1000 ", record.val_cd_l1_x1000,
                                                 ", CD-L2 x1000 ", record.val_cd_l2_x1000))
              << " (" << record.seconds << " s)";
    // Weights first: a crash between the two leaves a checkpoint one epoch behind, never ahead.
    model.Save(result.weights_path);
    SaveCheckpoint(result.checkpoint_path, options, net, &optimizer, epoch, result.history);
    WriteLogAndCurve(options.out_dir, result.history);
  }
  result.peak_rss_kb = PeakRssKb();
  return result;
}

}  // namespace caoa
