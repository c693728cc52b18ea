#include "caoa/eval/scan2cad_benchmark.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <list>
#include <map>
#include <set>

#include "caoa/io/json.h"
#include "caoa/util/check.h"
#include "caoa/util/logging.h"
#include "caoa/util/string.h"

namespace caoa {

void BenchmarkOptions::Check() const {
  const std::pair<const char*, double> thresholds[] = {{"--max-translation", max_translation_m},
                                                       {"--max-rotation", max_rotation_deg},
                                                       {"--max-scale", max_scale_percent}};
  for (const auto& [option, value] : thresholds) {
    CAOA_CHECK_INPUT(std::isfinite(value) && value >= 0, option,
                     "must be a finite number >= 0, got " << value);
  }
}

AlignmentErrors ComputeAlignmentErrors(const Pose9& predicted, const Pose9& ground_truth,
                                       Symmetry symmetry) {
  AlignmentErrors errors;
  errors.translation_m = (predicted.translation - ground_truth.translation).norm();
  errors.scale_percent =
      100.0 * std::abs(predicted.scale.cwiseQuotient(ground_truth.scale).mean() - 1.0);
  // A zero rotation stays zero (|dot| = 0: 180 degrees) and a NaN one NaN (a miss).
  Eigen::Vector4d q = predicted.rotation.coeffs();
  const double norm = q.norm();
  if (norm > 0 && std::isfinite(norm)) q /= norm;
  // Symmetric copies q_gt * rot_y(2 pi i / m), right-multiplied: about the CAD's own up axis.
  const int m = SymmetryOrder(symmetry);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < m; ++i) {
    const Eigen::Quaterniond copy = ground_truth.rotation * RotationAboutY(2.0 * M_PI * i / m);
    const double dot = std::abs(q.dot(copy.normalized().coeffs()));
    const double degrees = 2.0 * std::acos(std::min(dot, 1.0)) * (180.0 / M_PI);  // np.rad2deg
    if (std::isnan(degrees)) {
      best = degrees;  // np.min of a list holding a NaN is NaN.
      break;
    }
    best = std::min(best, degrees);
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

namespace {

// BenchmarkPoseInScan of model i, with an InputError naming the scan and model when its pose
// cannot be decomposed (two flat axes or non-finite numbers: no real annotation has them).
Pose9 GroundTruthPoseInScan(const ScanAnnotation& scan, size_t i) {
  const AlignedModel& model = scan.aligned_models[i];
  try {
    return BenchmarkPoseInScan(scan.world_from_scan, model);
  } catch (const InputError&) {
    throw;
  } catch (const Error& error) {
    throw InputError("annotations", StrCat("scan ", scan.id_scan, ", aligned_models[", i, "] (",
                                           model.Key(), "): its pose cannot be decomposed: ",
                                           error.what()));
  }
}

// The id as a user meant it, for the warning about ids with spaces: Trim's six ASCII spaces
// (Python's strip() also drops \x1c-\x1f) and a UTF-8 byte-order mark (which the public script's
// open() keeps in the first field of a file).
std::string StripSpaceAndBom(std::string text) {
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
  return Trim(text);
}

// Warnings about one prediction file, each kind once: its first line and how many rows have it.
class FileWarnings {
 public:
  FileWarnings(const std::string& path, bool strict) : path_(path), strict_(strict) {}
  void Add(int kind, const PredictionRow& row, const std::string& text) {
    if (strict_) {
      throw InputError(path_, StrCat("line ", row.line, ": ", text, " (refused with --strict)"));
    }
    auto [it, inserted] = notes_.try_emplace(kind, Note{row.line, 0, text});
    ++it->second.count;
  }
  void AppendTo(std::vector<std::string>* warnings) const {
    for (const auto& [kind, note] : notes_) {
      std::string warning = StrCat(path_, ": line ", note.line, ": ", note.text);
      if (note.count > 1) warning += StrCat(" (and ", note.count - 1, " more rows of this file)");
      warnings->push_back(warning);
    }
  }

 private:
  struct Note {
    int line;
    int count;
    std::string text;
  };
  std::string path_;
  bool strict_;
  std::map<int, Note> notes_;
};

constexpr int kKeyWithSpaces = 100;  // A FileWarnings kind after the PredictionRowIssue values.

}  // namespace

BenchmarkResult EvaluateBenchmark(const std::vector<ScanAnnotation>& annotations,
                                  const CadAppearances& appearances,
                                  const std::map<std::string, std::vector<PredictionRow>>& predictions,
                                  const BenchmarkOptions& options) {
  options.Check();
  BenchmarkResult result;
  auto warn = [&](const std::string& path, const std::string& message) {
    if (options.strict) throw InputError(path, message + " (refused with --strict)");
    result.warnings.push_back(path.empty() ? message : path + ": " + message);
  };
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
      warn("", "predictions for " + id_scan + " have no annotation; ignored");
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
    for (size_t i = 0; i < scan->aligned_models.size(); ++i) {
      gt_poses.push_back(GroundTruthPoseInScan(*scan, i));
    }

    const std::vector<PredictionRow>& rows = predictions.at(id_scan);
    const std::string path =
        !rows.empty() && !rows.front().path.empty() ? rows.front().path : id_scan + ".csv";
    if (rows.empty()) {
      warn(path, StrCat("no rows (an empty file): the scan counts with its ",
                        scan->aligned_models.size(), " models, none aligned, as in the public "
                                                     "script"));
    }
    const auto appearance_it = appearances.find(id_scan);
    if (appearance_it == appearances.end()) {
      warn("", "scan " + id_scan + " has no cad_appearances entry; its predictions are all " +
                   "skipped");
    }
    auto allowed_count = [&](const std::string& key) {
      if (appearance_it == appearances.end()) return 0;
      const auto count_it = appearance_it->second.find(key);
      return count_it == appearance_it->second.end() ? 0 : count_it->second;
    };
    FileWarnings file_warnings(path, options.strict);
    std::map<std::string, int> used;
    int prediction_index = -1;
    for (const PredictionRow& row : rows) {
      if (!row.header) {
        ++result.num_predictions;
        ++prediction_index;
      }
      // A row of one field is a string to the public script, whose first two characters make a
      // key that no scan has: skipped, as rows with keys outside the appearances.
      const std::string key = row.num_fields >= 2 ? row.catid_cad + "_" + row.id_cad : "";
      const int allowed = key.empty() ? 0 : allowed_count(key);
      if (used[key] >= allowed) {
        if (row.header) continue;
        ++result.num_predictions_skipped;
        if (allowed == 0 && !key.empty()) {
          const std::string stripped =
              StripSpaceAndBom(row.catid_cad) + "_" + StripSpaceAndBom(row.id_cad);
          if (stripped != key && allowed_count(stripped) > 0) {
            file_warnings.Add(kKeyWithSpaces, row,
                              "CAD '" + row.catid_cad + "','" + row.id_cad +
                                  "' matches no model of the scan only because of the spaces (or "
                                  "byte-order mark) around it: skipped, as by the public script, "
                                  "which does not strip fields");
          }
        }
        continue;
      }
      ++used[key];
      // The public script parses the numbers here and stops on one that is not a number.
      CAOA_CHECK_INPUT(row.error.empty(), path,
                       "line " << row.line << ": " << row.error
                               << " (the public Scan2CAD evaluator stops on this row too)");
      const auto sym_it = symmetry_of_cad.find(key);
      if (sym_it == symmetry_of_cad.end()) {
        // The public script would fail here (KeyError); we skip the row and say so.
        warn("", "scan " + id_scan + ": CAD " + key +
                     " is in cad_appearances but in no evaluated annotation; skipped");
        ++result.num_predictions_skipped;
        continue;
      }
      for (PredictionRowIssue issue : FindPredictionRowIssues(row)) {
        file_warnings.Add(static_cast<int>(issue), row, DescribePredictionRowIssue(row, issue));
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
        outcome.prediction_index = prediction_index;
        candidates.erase(it);
        break;
      }
    }
    file_warnings.AppendTo(&result.warnings);
  }
  return result;
}

std::vector<PredictionRow> GroundTruthAsPredictions(const ScanAnnotation& scan) {
  std::vector<PredictionRow> rows;
  for (size_t i = 0; i < scan.aligned_models.size(); ++i) {
    const AlignedModel& model = scan.aligned_models[i];
    PredictionRow row;
    row.catid_cad = model.catid_cad;
    row.id_cad = model.id_cad;
    row.pose = GroundTruthPoseInScan(scan, i);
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
  json["strict"] = options.strict;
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
