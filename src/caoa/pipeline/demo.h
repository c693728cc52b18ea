// The alignment half of `caoa demo`: a simulated world's scan (sim/demo_world.h) aligned with the
// shipped weights and scored against its annotation, with ground-truth masks and optionally the
// built-in segmenter's.
#pragma once

#include <string>

#include "caoa/eval/scan2cad_benchmark.h"

namespace caoa {

struct DemoOptions {
  std::string work_dir = "out/demo";  // Alignment outputs, embedding cache, benchmark.json.
  std::string models_dir;             // "" = DefaultModelsDir().
  int num_threads = 0;
  std::string segmenter;  // When set, a second row with the built-in segmenter's masks.
};

struct DemoResult {
  BenchmarkResult benchmark;  // Ground-truth masks.
  std::string render_path;
  // The viewer page of the scan (`caoa view`, viewer_page.h), "" when this binary was built
  // without the viewer's script; `viewer_note` then says why.
  std::string viewer_path, viewer_note;
  std::string table;  // Markdown (all nine classes).
  double align_seconds = 0.0;
};

// Aligns the scans of `world_dir` (a world folder with scan2cad/ annotations and the shapenet/
// library), scores them, writes <work_dir>/benchmark.json for the ground-truth masks.
DemoResult RunDemoJob(const DemoOptions& options, const std::string& world_dir);

}  // namespace caoa
