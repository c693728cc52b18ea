// Statistics of a set of Scan2CAD / S2C-Completion annotations: objects per scene, class mix,
// sizes and symmetry labels. Used to calibrate the simulated world against the real annotation.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "caoa/io/categories.h"
#include "caoa/io/scan2cad.h"

namespace caoa {

struct ClassStatistics {
  int count = 0;
  Eigen::Vector3d median_extent_m = Eigen::Vector3d::Zero();  // 2 * bbox * scale, CAD axes.
  std::map<Symmetry, int> symmetry_counts;
};

// Flat models (IsFlatModel, io/scan2cad.h; geometry/pose.h says why real annotations hold them)
// are scored as they are: no prediction can pass their scale test.
// "<scan> model <index> (<catid>_<id>)" of every flat model, in annotation order.
std::vector<std::string> FlatModelNames(const std::vector<ScanAnnotation>& scans);

struct AnnotationStatistics {
  int num_scans = 0;
  int num_models = 0;
  int num_with_instance = 0;  // scannet_instance_id >= 0.
  // Flat models (IsFlatModel) are counted as they are in every statistic (their near-zero extent
  // enters the class medians), and reported here as well.
  int num_flat_models = 0;
  int num_scans_with_flat_models = 0;
  double median_models_per_scan = 0;
  int p90_models_per_scan = 0;
  int max_models_per_scan = 0;
  std::map<BenchmarkClass, ClassStatistics> per_class;
};

AnnotationStatistics ComputeAnnotationStatistics(const std::vector<ScanAnnotation>& scans);

// A Markdown table of `simulated` beside `real` (omit real with an empty label).
std::string FormatStatisticsComparison(const AnnotationStatistics& simulated,
                                       const AnnotationStatistics* real);

}  // namespace caoa
