#include "caoa/eval/scan2cad_benchmark.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <list>
#include <set>

#include "caoa/io/json.h"
#include "caoa/util/check.h"
#include "caoa/util/logging.h"

namespace caoa {

void BenchmarkOptions::Check() const {
  CAOA_CHECK(max_translation_m >= 0 && max_rotation_deg >= 0 && max_scale_percent >= 0)
      << "thresholds must be non-negative";
}

AlignmentErrors ComputeAlignmentErrors(const Pose9& predicted, const Pose9& ground_truth,
                                       Symmetry symmetry) {
  AlignmentErrors errors;
  errors.translation_m = (predicted.translation - ground_truth.translation).norm();
  errors.scale_percent =
      100.0 * std::abs(predicted.scale.cwiseQuotient(ground_truth.scale).mean() - 1.0);
  // Symmetric copies q_gt * rot_y(2 pi i / m), right-multiplied: about the CAD's own up axis.
  const int m = SymmetryOrder(symmetry);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < m; ++i) {
    const Eigen::Quaterniond copy = ground_truth.rotation * RotationAboutY(2.0 * M_PI * i / m);
    best = std::min(best, RotationErrorDegrees(predicted.rotation, copy));
  }
  errors.rotation_deg = best;
  return errors;
}

int BenchmarkResult::Aligned() const {
  int n = 0;
  for (const auto& [scan, counts] : per_scan) n += counts.aligned;
  return n;
}

int BenchmarkResult::Total() const {
  int n = 0;
  for (const auto& [scan, counts] : per_scan) n += counts.total;
  return n;
}

double BenchmarkResult::InstanceAverage() const {
  const int total = Total();
  return total > 0 ? static_cast<double>(Aligned()) / total : 0.0;
}

double BenchmarkResult::ClassAverage() const {
  double sum = 0.0;
  int classes = 0;
  for (const auto& [c, counts] : per_class) {
    if (counts.total == 0) continue;
    sum += counts.Accuracy();
    ++classes;
  }
  return classes > 0 ? sum / classes : 0.0;
}

BenchmarkResult EvaluateBenchmark(const std::vector<ScanAnnotation>& annotations,
                                  const CadAppearances& appearances,
                                  const std::map<std::string, std::vector<PredictionRow>>& predictions,
                                  const BenchmarkOptions& options) {
  options.Check();
  BenchmarkResult result;
  // CAD model -> symmetry, from the GT of the evaluated scans (the script's cad2info).
  std::map<std::string, Symmetry> symmetry_of_cad;
  std::map<std::string, const ScanAnnotation*> evaluated;
  for (const ScanAnnotation& scan : annotations) {
    if (!predictions.count(scan.id_scan)) continue;
    CAOA_CHECK_INPUT(!evaluated.count(scan.id_scan), "annotations",
                     "scan " << scan.id_scan << " is annotated twice");
    evaluated[scan.id_scan] = &scan;
    for (const AlignedModel& model : scan.aligned_models) symmetry_of_cad[model.Key()] = model.sym;
  }
  for (const auto& [id_scan, rows] : predictions) {
    if (!evaluated.count(id_scan)) {
      result.warnings.push_back("predictions for " + id_scan + " have no annotation; ignored");
    }
  }

  for (const auto& [id_scan, scan] : evaluated) {
    ClassCounts& scan_counts = result.per_scan[id_scan];
    // GT models still unmatched, per synset, in file order.
    std::map<std::string, std::list<int>> remaining;
    const size_t first_outcome = result.outcomes.size();
    for (size_t i = 0; i < scan->aligned_models.size(); ++i) {
      const AlignedModel& model = scan->aligned_models[i];
      remaining[model.catid_cad].push_back(static_cast<int>(i));
      ++result.per_class[BenchmarkClassOfSynset(model.catid_cad)].total;
      ++scan_counts.total;
      result.outcomes.push_back({id_scan, static_cast<int>(i), model.catid_cad, model.id_cad});
    }
    std::vector<Pose9> gt_poses;
    for (const AlignedModel& model : scan->aligned_models) {
      gt_poses.push_back(BenchmarkPoseInScan(scan->world_from_scan, model));
    }

    const auto appearance_it = appearances.find(id_scan);
    if (appearance_it == appearances.end()) {
      result.warnings.push_back("scan " + id_scan + " has no cad_appearances entry; its " +
                                "predictions are all skipped");
    }
    std::map<std::string, int> used;
    const std::vector<PredictionRow>& rows = predictions.at(id_scan);
    for (size_t r = 0; r < rows.size(); ++r) {
      const PredictionRow& row = rows[r];
      ++result.num_predictions;
      const std::string key = row.catid_cad + "_" + row.id_cad;
      int allowed = 0;
      if (appearance_it != appearances.end()) {
        const auto count_it = appearance_it->second.find(key);
        if (count_it != appearance_it->second.end()) allowed = count_it->second;
      }
      if (used[key] >= allowed) {
        ++result.num_predictions_skipped;
        continue;
      }
      ++used[key];
      const auto sym_it = symmetry_of_cad.find(key);
      if (sym_it == symmetry_of_cad.end()) {
        // The public script would fail here (KeyError); we skip the row and say so.
        result.warnings.push_back("scan " + id_scan + ": CAD " + key +
                                  " is in cad_appearances but in no evaluated annotation; skipped");
        ++result.num_predictions_skipped;
        continue;
      }
      auto& candidates = remaining[row.catid_cad];
      for (auto it = candidates.begin(); it != candidates.end(); ++it) {
        const AlignmentErrors errors =
            ComputeAlignmentErrors(row.pose, gt_poses[*it], sym_it->second);
        if (!errors.Passes(options)) continue;
        ++scan_counts.aligned;
        ++result.per_class[BenchmarkClassOfSynset(row.catid_cad)].aligned;
        GroundTruthOutcome& outcome = result.outcomes[first_outcome + *it];
        outcome.aligned = true;
        outcome.prediction_index = static_cast<int>(r);
        candidates.erase(it);
        break;
      }
    }
  }
  return result;
}

std::vector<PredictionRow> GroundTruthAsPredictions(const ScanAnnotation& scan) {
  std::vector<PredictionRow> rows;
  for (const AlignedModel& model : scan.aligned_models) {
    PredictionRow row;
    row.catid_cad = model.catid_cad;
    row.id_cad = model.id_cad;
    row.pose = BenchmarkPoseInScan(scan.world_from_scan, model);
    const auto q = row.pose.RotationWxyz();
    row.raw_wxyz = Eigen::Vector4d(q[0], q[1], q[2], q[3]);
    rows.push_back(row);
  }
  return rows;
}

std::string FormatBenchmarkTable(const std::vector<std::pair<std::string, BenchmarkResult>>& rows,
                                 TableLayout layout) {
  const std::vector<BenchmarkClass> classes =
      layout == TableLayout::kPaper ? PaperTableClasses() : AllBenchmarkClasses();
  std::string out = "| method |";
  std::string rule = "|---|";
  for (BenchmarkClass c : classes) {
    out += std::string(" ") +
           (layout == TableLayout::kPaper ? PaperColumnName(c) : BenchmarkClassName(c)) + " |";
    rule += "---:|";
  }
  out += " class avg | avg |\n";
  rule += "---:|---:|\n";
  out += rule;
  char cell[32];
  for (const auto& [label, result] : rows) {
    out += "| " + label + " |";
    for (BenchmarkClass c : classes) {
      const auto it = result.per_class.find(c);
      if (it == result.per_class.end() || it->second.total == 0) {
        out += " - |";
      } else {
        std::snprintf(cell, sizeof(cell), " %.2f |", 100.0 * it->second.Accuracy());
        out += cell;
      }
    }
    std::snprintf(cell, sizeof(cell), " %.2f | %.2f |\n", 100.0 * result.ClassAverage(),
                  100.0 * result.InstanceAverage());
    out += cell;
  }
  return out;
}

std::string BenchmarkResultToJson(const BenchmarkResult& result, const BenchmarkOptions& options) {
  Json json;
  json["thresholds"] = {{"translation_m", options.max_translation_m},
                        {"rotation_deg", options.max_rotation_deg},
                        {"scale_percent", options.max_scale_percent}};
  json["instance_average"] = result.InstanceAverage();
  json["class_average"] = result.ClassAverage();
  json["aligned"] = result.Aligned();
  json["total"] = result.Total();
  json["num_scans"] = result.NumScans();
  json["num_predictions"] = result.num_predictions;
  json["num_predictions_skipped"] = result.num_predictions_skipped;
  Json classes = Json::object();
  for (const auto& [c, counts] : result.per_class) {
    classes[BenchmarkClassName(c)] = {
        {"aligned", counts.aligned}, {"total", counts.total}, {"accuracy", counts.Accuracy()}};
  }
  json["per_class"] = classes;
  Json scans = Json::object();
  for (const auto& [scan, counts] : result.per_scan) {
    scans[scan] = {{"aligned", counts.aligned}, {"total", counts.total},
                   {"accuracy", counts.Accuracy()}};
  }
  json["per_scan"] = scans;
  json["warnings"] = result.warnings;
  return json.dump(1) + "\n";
}

}  // namespace caoa
