// `caoa scan-stats`: how a scan looks next to the CAD models annotated in it. It measures what
// makes real scans hard and what a simulated twin of a real scan must reproduce: how densely and
// how completely the posed CAD surfaces are observed, how far the ground-truth instance masks lie
// from their models (noise, and leakage into touching neighbours and the floor), the segment
// sizes of the over-segmentation, and how much of each object's 1 m context belongs to no
// annotated object. With a reference (the statistics of another scan set, e.g. the real
// scene0000_00), it writes the side-by-side table with the ratio of every median.
//
// Definitions (all distances in metres, the raw scan frame):
//   posed CAD surface    the library mesh of each annotated model at inverse(world_from_scan) *
//                        world_from_cad, sampled uniformly at `samples_per_m2`; distances to it
//                        are distances to the nearest sample (bias below half the sample spacing,
//                        3.5 mm at the default density)
//   observed share       of one model: the share of its surface samples within `tolerance` of a
//                        scan vertex (reported at `observed_tolerances_m`)
//   GT mask              the vertices of the ScanNet instance the annotation ties to the model
//                        (FindTruthInstances: its scannet_instance_id, else the association)
//   off-CAD share        of one mask: the share of its vertices farther than `leak_distance_m`
//                        from the model's posed surface (leakage into neighbours, floor, walls)
//   context box          the model's annotated box (center, bbox half extent, its pose) with
//                        every side length grown by `context_m` (as ExtractObjectAndContext);
//                        its unannotated share: the share of the scan vertices inside that
//                        belong to no annotated model's mask
//   vertex density       scan vertices per m^2 of the scan mesh's surface
#pragma once

#include <string>
#include <vector>

#include "caoa/io/json.h"

namespace caoa {

struct ScanStatisticsOptions {
  std::vector<std::string> scans;  // ScanNet scene folders (mesh, segs, aggregation).
  // S2C per-scene file, folder of them, or a full_annotations.json holding every scan.
  std::string annotations;
  std::string library;  // CAD library root (ShapeNet layout) with the annotated models.
  std::string out_dir;
  std::string label = "scans";      // Names the column of the table ("real", "twin", ...).
  std::string reference;            // Optional: a statistics.json written by this job before.
  double samples_per_m2 = 20000.0;  // CAD surface samples per m^2 (7 mm apart).
  int max_samples_per_model = 200000;
  std::vector<double> observed_tolerances_m = {0.03, 0.05};
  double leak_distance_m = 0.05;
  double context_m = 1.0;
  uint64_t seed = 1;   // Surface sampling.
  void Check() const;  // Throws InputError naming the option or file.
};

// One annotated model of one scan.
struct ModelStatistics {
  std::string scan_id;
  int model_index = 0;
  std::string model;      // "catid_id".
  std::string category;   // Benchmark class.
  bool has_mesh = false;  // The library has the model (else only the context box is measured).
  double surface_m2 = 0.0;
  std::vector<double> observed_share;  // Per tolerance; -1 without mesh.
  int mask_vertices = 0;               // 0: no instance.
  double mask_distance_median_m = -1.0, mask_distance_p90_m = -1.0;  // -1: no mask or mesh.
  double mask_off_cad_share = -1.0;
  int context_vertices = 0;
  double context_unannotated_share = -1.0;  // -1: an empty box.
};

struct ScanStatisticsOne {
  std::string scan_id;
  int vertices = 0;
  double surface_m2 = 0.0;
  double vertices_per_m2 = 0.0;
  double mean_vertex_spacing_m = 0.0;  // Mean distance to the nearest other vertex.
  int segments = 0;
  std::vector<int> segment_sizes;  // Vertices per segment, ascending.
  int instances = 0;               // Aggregation segGroups.
  int annotated_models = 0;
  int models_with_mask = 0;
  int models_with_mesh = 0;
  // Aggregation instances that no annotated model is tied to, and not wall / floor / ceiling:
  // the clutter without a CAD model. Their vertex counts and box diagonals.
  int unmodelled_instances = 0;
  std::vector<double> unmodelled_diagonal_m;
  double seconds = 0.0;
};

struct ScanStatistics {
  std::string label;
  std::vector<ScanStatisticsOne> scans;
  std::vector<ModelStatistics> models;
  std::vector<std::string> skipped;  // "scan: reason" of scans that could not be measured.
};

// Measures one scan (throws InputError on an unreadable scan or annotation).
ScanStatistics MeasureScanStatistics(const ScanStatisticsOptions& options);

// The summary (medians and 90th percentiles over models / scans) and every row, as JSON; and the
// Markdown table, beside `reference` when it is not null.
Json ScanStatisticsJson(const ScanStatistics& statistics, const ScanStatisticsOptions& options);
std::string ScanStatisticsMarkdown(const Json& statistics, const Json* reference);

struct ScanStatisticsReport {
  ScanStatistics statistics;
  std::string json_path, markdown_path;
};

// Measures every scan, writes <out>/statistics.json and <out>/statistics.md (atomically).
ScanStatisticsReport RunScanStatisticsJob(const ScanStatisticsOptions& options);

}  // namespace caoa
