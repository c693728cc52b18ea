// `caoa benchmark`: the CAOA paper's Table 1 (alignment accuracy per class for FPFH, SHOT and the
// CAOA ablations, with predicted and with ground-truth masks), its claims, and its Table 3
// (runtime per scene for 7, 16 and 20 objects), regenerated on simulated worlds (made by sim/:
// `caoa simulate` and sim/runtime_world.h) and written as Markdown, CSV and PNG charts with the
// paper's figures beside ours.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/io/scannet.h"
#include "caoa/pipeline/scan_objects.h"

namespace caoa {

// One scene of the runtime table: a world folder holding one scan with `objects` annotated objects.
struct RuntimeWorld {
  int objects = 0;
  std::string world_dir;
};

struct BenchmarkRunOptions {
  std::string world_dir;  // scans/, shapenet/, scan2cad/ (a `caoa simulate` world).
  // The CAD library of the CAOA and baseline rows; empty = <world>/shapenet (a procedural world)
  // or, for a ScanNet twin (`caoa simulate --world twin`, no shapenet/), the pool its world.json
  // names.
  std::string library_dir;
  std::string models_dir;       // The shipped weights plus the ablations' (models/README.md).
  std::string work_dir;         // Alignment outputs of every row (<work>/<row>/...).
  std::string docs_dir;         // benchmark.md, benchmark_table1.csv, *.png.
  std::string command;          // The command line, quoted in the Markdown.
  int max_scans = 0;            // CAOA rows: the first N scans (sorted); 0 = all.
  int baseline_max_scans = 25;  // FPFH / SHOT rows (about 1 s per object): the first N scans.
  bool run_baselines = true;
  std::vector<RuntimeWorld> runtime_worlds;  // The runtime table's rows; empty = no table.
  int num_threads = 0;
  // The built-in segmenter for the predicted-mask rows; unset = those rows are left out (and
  // the report says so).
  std::function<ScanObjects(const ScanNetScene&)> segment;
  std::string segmenter_name = "built-in segmenter";
  std::string LibraryDir() const;  // library_dir, or the world's library as above.
  bool IsTwinWorld() const;        // world.json says "twin".
  void Check() const;              // Throws InputError.
};

struct BenchmarkRow {
  std::string label;
  std::string masks;  // "gt" or "predicted".
  BenchmarkResult result;
  int scans = 0;
  double alignment_seconds = 0.0;  // Sum over scans, alignment only.
  double segmentation_seconds = 0.0;
};

struct RuntimeRow {
  int objects = 0;  // Annotated objects placed in the scene.
  int aligned_objects = 0;
  double caoa_seconds = 0.0;          // Alignment (GT masks), all objects.
  double segmentation_seconds = 0.0;  // Built-in segmenter, NaN without one.
  double fpfh_seconds = 0.0, shot_seconds = 0.0;
};

struct BenchmarkReport {
  std::vector<BenchmarkRow> rows;
  std::vector<RuntimeRow> runtime;
  std::vector<std::string> claims;  // "held" / "not held" lines.
  std::string markdown_path, csv_path, chart_path;
};

BenchmarkReport RunBenchmark(const BenchmarkRunOptions& options);

}  // namespace caoa
