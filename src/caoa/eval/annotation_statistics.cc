#include "caoa/eval/annotation_statistics.h"

#include <algorithm>
#include <cstdio>

#include "caoa/util/check.h"

namespace caoa {
namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace

std::vector<std::string> FlatModelNames(const std::vector<ScanAnnotation>& scans) {
  std::vector<std::string> names;
  for (const ScanAnnotation& scan : scans) {
    for (size_t m = 0; m < scan.aligned_models.size(); ++m) {
      if (!IsFlatModel(scan.aligned_models[m])) continue;
      names.push_back(scan.id_scan + " model " + std::to_string(m) + " (" +
                      scan.aligned_models[m].Key() + ")");
    }
  }
  return names;
}

AnnotationStatistics ComputeAnnotationStatistics(const std::vector<ScanAnnotation>& scans) {
  AnnotationStatistics stats;
  std::vector<double> per_scan;
  std::map<BenchmarkClass, std::array<std::vector<double>, 3>> extents;
  for (const ScanAnnotation& scan : scans) {
    ++stats.num_scans;
    per_scan.push_back(static_cast<double>(scan.aligned_models.size()));
    stats.max_models_per_scan =
        std::max(stats.max_models_per_scan, static_cast<int>(scan.aligned_models.size()));
    bool any_flat = false;
    for (const AlignedModel& model : scan.aligned_models) {
      ++stats.num_models;
      if (IsFlatModel(model)) {
        ++stats.num_flat_models;
        any_flat = true;
      }
      stats.num_with_instance += model.scannet_instance_id >= 0;
      const BenchmarkClass c = BenchmarkClassOfSynset(model.catid_cad);
      ClassStatistics& class_stats = stats.per_class[c];
      ++class_stats.count;
      ++class_stats.symmetry_counts[model.sym];
      for (int k = 0; k < 3; ++k) {
        extents[c][k].push_back(2.0 * model.bbox[k] * std::abs(model.world_from_cad.scale[k]));
      }
    }
    stats.num_scans_with_flat_models += any_flat;
  }
  stats.median_models_per_scan = Median(per_scan);
  if (!per_scan.empty()) {
    std::sort(per_scan.begin(), per_scan.end());
    stats.p90_models_per_scan = static_cast<int>(per_scan[static_cast<size_t>(0.9 * (per_scan.size() - 1))]);
  }
  for (auto& [c, class_stats] : stats.per_class) {
    for (int k = 0; k < 3; ++k) class_stats.median_extent_m[k] = Median(extents[c][k]);
  }
  return stats;
}

std::string FormatStatisticsComparison(const AnnotationStatistics& sim,
                                       const AnnotationStatistics* real) {
  std::string out;
  char line[512];
  auto row = [&](const char* name, const std::string& a, const std::string& b) {
    std::snprintf(line, sizeof(line), "| %s | %s | %s |\n", name, a.c_str(), b.c_str());
    out += line;
  };
  auto fmt = [](const char* format, double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), format, value);
    return std::string(buffer);
  };
  out += "| statistic | simulated | real S2C-Completion |\n|---|---:|---:|\n";
  row("scans", std::to_string(sim.num_scans), real ? std::to_string(real->num_scans) : "-");
  row("annotated models", std::to_string(sim.num_models), real ? std::to_string(real->num_models) : "-");
  row("with a ScanNet instance", fmt("%.1f%%", 100.0 * sim.num_with_instance / std::max(1, sim.num_models)),
      real ? fmt("%.1f%%", 100.0 * real->num_with_instance / std::max(1, real->num_models)) : "-");
  row("flat models (one scale ~0), counted as they are",
      StrCat(sim.num_flat_models, " in ", sim.num_scans_with_flat_models, " scans"),
      real ? StrCat(real->num_flat_models, " in ", real->num_scans_with_flat_models, " scans")
           : "-");
  row("models per scan: median", fmt("%.1f", sim.median_models_per_scan),
      real ? fmt("%.1f", real->median_models_per_scan) : "-");
  row("models per scan: 90th percentile", std::to_string(sim.p90_models_per_scan),
      real ? std::to_string(real->p90_models_per_scan) : "-");
  row("models per scan: max", std::to_string(sim.max_models_per_scan),
      real ? std::to_string(real->max_models_per_scan) : "-");
  for (BenchmarkClass c : AllBenchmarkClasses()) {
    auto describe = [c](const AnnotationStatistics& s) -> std::string {
      const auto it = s.per_class.find(c);
      if (it == s.per_class.end()) return "0";
      const ClassStatistics& cs = it->second;
      char buffer[256];
      const int sym = cs.count - (cs.symmetry_counts.count(Symmetry::kNone)
                                      ? cs.symmetry_counts.at(Symmetry::kNone) : 0);
      std::snprintf(buffer, sizeof(buffer), "%.1f%%, %.2f/%.2f/%.2f m, %.0f%% sym",
                    100.0 * cs.count / std::max(1, s.num_models), cs.median_extent_m.x(),
                    cs.median_extent_m.y(), cs.median_extent_m.z(),
                    100.0 * sym / std::max(1, cs.count));
      return buffer;
    };
    const std::string name = std::string("class ") + BenchmarkClassName(c) + " (share, median extent, symmetric)";
    row(name.c_str(), describe(sim), real ? describe(*real) : "-");
  }
  return out;
}

}  // namespace caoa
