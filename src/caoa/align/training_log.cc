#include "caoa/align/training_log.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "caoa/render/image.h"
#include "caoa/render/plot.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {

void TrainLoopOptions::Check() const {
  CAOA_CHECK_INPUT(epochs >= 1, "--epochs", "must be >= 1, got " << epochs);
  CAOA_CHECK_INPUT(batch_size >= 1, "--batch-size", "must be >= 1, got " << batch_size);
  CAOA_CHECK_INPUT(learning_rate > 0 && min_learning_rate >= 0 &&
                       min_learning_rate <= learning_rate,
                   "--lr", "need 0 <= min lr <= lr, got " << min_learning_rate << ", "
                                                           << learning_rate);
  CAOA_CHECK_INPUT(weight_decay >= 0, "--weight-decay", "must be >= 0");
  CAOA_CHECK_INPUT(num_threads >= 0, "--threads", "must be >= 0");
}

double CosineLearningRate(double initial, double minimum, int epoch, int total_epochs) {
  if (total_epochs <= 1) return initial;
  const double progress = std::min(1.0, std::max(0.0, epoch / static_cast<double>(total_epochs)));
  return minimum + 0.5 * (initial - minimum) * (1.0 + std::cos(M_PI * progress));
}

TrainingLog::TrainingLog(std::string csv_path, std::string png_path, std::string title)
    : csv_path_(std::move(csv_path)), png_path_(std::move(png_path)), title_(std::move(title)) {}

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
    record.epoch = std::stoi(fields[0]);
    record.learning_rate = std::stod(fields[1]);
    record.train_loss = std::stod(fields[2]);
    record.validation_loss = std::stod(fields[3]);
    record.seconds = std::stod(fields[4]);
    for (size_t i = 5; i < fields.size(); ++i) {
      record.metrics.emplace_back(header[i], std::stod(fields[i]));
    }
    if (record.epoch <= last_epoch) records_.push_back(record);
  }
}

void TrainingLog::Append(const EpochRecord& record) {
  records_.push_back(record);
  WriteFiles();
}

void TrainingLog::WriteFiles() const {
  if (records_.empty()) return;
  if (!csv_path_.empty()) {
    std::ostringstream csv;
    csv.precision(8);
    csv << "epoch,learning_rate,train_loss,validation_loss,seconds";
    for (const auto& metric : records_.front().metrics) csv << "," << metric.first;
    csv << "\n";
    for (const EpochRecord& r : records_) {
      csv << r.epoch << "," << r.learning_rate << "," << r.train_loss << "," << r.validation_loss
          << "," << r.seconds;
      for (const auto& metric : r.metrics) csv << "," << metric.second;
      csv << "\n";
    }
    WriteFileAtomic(csv_path_, csv.str());
  }
  if (!png_path_.empty()) {
    std::vector<double> epochs, train, validation;
    for (const EpochRecord& r : records_) {
      epochs.push_back(r.epoch);
      train.push_back(r.train_loss);
      validation.push_back(r.validation_loss);
    }
    LineChart chart;
    chart.title = title_;
    chart.x_label = "epoch";
    chart.y_label = "loss";
    chart.AddSeries("train", epochs, train);
    chart.AddSeries("validation", epochs, validation);
    WritePng(png_path_, chart.Render());
  }
}

}  // namespace caoa
