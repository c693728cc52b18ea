#include "caoa/pipeline/learning_curves.h"

#include <cmath>
#include <limits>

#include "caoa/render/image.h"
#include "caoa/render/plot.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

double MetricOf(const EpochRecord& record, const std::string& name) {
  for (const auto& [metric, value] : record.metrics) {
    if (metric == name) return value;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

void WriteLossCurve(const std::string& path, const std::string& title,
                    const std::vector<EpochRecord>& history) {
  if (history.empty()) return;
  std::vector<double> epochs, train, validation;
  for (const EpochRecord& r : history) {
    epochs.push_back(r.epoch);
    train.push_back(r.train_loss);
    validation.push_back(r.validation_loss);
  }
  LineChart chart;
  chart.title = title;
  chart.x_label = "epoch";
  chart.y_label = "loss";
  chart.AddSeries("train", epochs, train);
  chart.AddSeries("validation", epochs, validation);
  WritePng(path, chart.Render());
}

void WriteCapcmCurve(const std::string& path, const std::vector<EpochRecord>& history) {
  LineChart chart;
  chart.title = "CAPCM training";
  chart.x_label = "epoch";
  chart.y_label = "CD-L1";
  chart.log_y = true;
  std::vector<double> epochs, train, val;
  for (const EpochRecord& r : history) {
    epochs.push_back(r.epoch);
    train.push_back(r.train_loss);
    val.push_back(MetricOf(r, "val_cd_l1_x1000") / 1000.0);
  }
  chart.AddSeries("train loss (coarse + fine CD-L1, normalised)", epochs, train);
  if (!history.empty() && !std::isnan(MetricOf(history.back(), "val_cd_l1_x1000"))) {
    chart.AddSeries("validation CD-L1 (dataset units)", epochs, val);
  }
  WritePng(path, chart.Render());
}

EpochCallback LossCurveWriter(const std::string& dir, const std::string& name) {
  const std::string path = JoinPaths(dir, name + "_curve.png");
  const std::string title = name + " learning curve";
  return [path, title](const std::vector<EpochRecord>& history) {
    WriteLossCurve(path, title, history);
  };
}

EpochCallback CapcmCurveWriter(const std::string& dir) {
  const std::string path = JoinPaths(dir, "curve.png");
  return [path](const std::vector<EpochRecord>& history) { WriteCapcmCurve(path, history); };
}

}  // namespace caoa
