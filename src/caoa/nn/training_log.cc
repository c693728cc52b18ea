#include "caoa/nn/training_log.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {

void TrainLoopOptions::Check() const {
  CAOA_CHECK_INPUT(epochs >= 1, "--epochs", "must be >= 1, got " << epochs);
  CAOA_CHECK_INPUT(batch_size >= 1, "--batch-size", "must be >= 1, got " << batch_size);
  CAOA_CHECK_INPUT(
      learning_rate > 0 && min_learning_rate >= 0 && min_learning_rate <= learning_rate, "--lr",
      "need 0 <= min lr <= lr, got " << min_learning_rate << ", " << learning_rate);
  CAOA_CHECK_INPUT(weight_decay >= 0, "--weight-decay", "must be >= 0");
  CAOA_CHECK_INPUT(lr_step_epochs >= 1 && lr_gamma > 0 && lr_gamma <= 1, "--lr-step",
                   "need lr_step_epochs >= 1 and 0 < lr_gamma <= 1");
  CAOA_CHECK_INPUT(num_threads >= 0, "--threads", "must be >= 0");
  distributed.Check();
  CAOA_CHECK_INPUT(batch_size >= distributed.world_size, "--batch-size",
                   "the global batch (" << batch_size << ") must have a sample for each of the "
                                        << distributed.world_size << " ranks");
}

double CosineLearningRate(double initial, double minimum, int epoch, int total_epochs) {
  if (total_epochs <= 1) return initial;
  const double progress = std::min(1.0, std::max(0.0, epoch / static_cast<double>(total_epochs)));
  return minimum + 0.5 * (initial - minimum) * (1.0 + std::cos(M_PI * progress));
}

double ScheduledLearningRate(const TrainLoopOptions& o, int epoch) {
  switch (o.schedule) {
    case LearningRateSchedule::kCosine:
      return CosineLearningRate(o.learning_rate, o.min_learning_rate, epoch, o.epochs);
    case LearningRateSchedule::kStep:
      return std::max(o.learning_rate * std::pow(o.lr_gamma, epoch / o.lr_step_epochs),
                      o.min_learning_rate);
    case LearningRateSchedule::kCosineToLastEpoch: {
      const double progress = static_cast<double>(epoch) / std::max(1, o.epochs - 1);
      const double rate =
          o.min_learning_rate + 0.5 * (o.learning_rate - o.min_learning_rate) *
                                    (1.0 + std::cos(M_PI * std::min(1.0, progress)));
      return std::max(rate, o.min_learning_rate);
    }
  }
  return o.learning_rate;
}

TrainingLog::TrainingLog(std::string csv_path, TrainingLogFormat format)
    : csv_path_(std::move(csv_path)), format_(format) {}

void TrainingLog::LoadExisting(int last_epoch) {
  records_.clear();
  if (csv_path_.empty() || !FileExists(csv_path_)) return;
  std::istringstream lines(ReadFileToString(csv_path_));
  std::string line;
  std::vector<std::string> header;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) fields.push_back(cell);
    if (header.empty()) {
      header = fields;
      continue;
    }
    if (fields.size() != header.size() || fields.size() < 5) continue;
    EpochRecord record;
    record.validation_loss = std::numeric_limits<double>::quiet_NaN();
    for (size_t i = 0; i < fields.size(); ++i) {
      const double value =
          fields[i].empty() ? std::numeric_limits<double>::quiet_NaN() : std::stod(fields[i]);
      if (header[i] == "epoch") {
        record.epoch = static_cast<int>(value);
      } else if (header[i] == "learning_rate") {
        record.learning_rate = value;
      } else if (header[i] == "train_loss") {
        record.train_loss = value;
      } else if (header[i] == "validation_loss") {
        record.validation_loss = value;
      } else if (header[i] == "seconds") {
        record.seconds = value;
      } else {
        record.metrics.emplace_back(header[i], value);
      }
    }
    if (record.epoch <= last_epoch) records_.push_back(record);
  }
}

void TrainingLog::Append(const EpochRecord& record) {
  records_.push_back(record);
  if (!csv_path_.empty()) WriteFileAtomic(csv_path_, ToCsv());
}

std::string TrainingLog::ToCsv() const {
  std::ostringstream csv;
  csv.precision(format_.precision);
  const auto cell = [&](double value) {
    if (format_.nan_as_empty && std::isnan(value)) return;
    csv << value;
  };
  csv << "epoch,learning_rate,train_loss";
  if (format_.validation_loss_column) csv << ",validation_loss";
  if (!format_.seconds_last) csv << ",seconds";
  if (!records_.empty()) {
    for (const auto& metric : records_.front().metrics) csv << "," << metric.first;
  }
  if (format_.seconds_last) csv << ",seconds";
  csv << "\n";
  for (const EpochRecord& r : records_) {
    csv << r.epoch << ",";
    cell(r.learning_rate);
    csv << ",";
    cell(r.train_loss);
    if (format_.validation_loss_column) {
      csv << ",";
      cell(r.validation_loss);
    }
    if (!format_.seconds_last) {
      csv << ",";
      cell(r.seconds);
    }
    for (const auto& metric : r.metrics) {
      csv << ",";
      cell(metric.second);
    }
    if (format_.seconds_last) {
      csv << ",";
      cell(r.seconds);
    }
    csv << "\n";
  }
  return csv.str();
}

}  // namespace caoa
