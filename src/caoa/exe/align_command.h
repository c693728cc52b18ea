// `caoa align` (CAD alignment of scans, CAOA or a classical baseline) and `caoa demo` (a small
// simulated scene aligned with the shipped weights and scored, end to end).
#pragma once

#include <functional>
#include <string>

#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/pipeline/align_job.h"

namespace caoa {

// The shipped weights: $CAOA_MODELS when set, else <source tree>/models/caoa.
std::string DefaultModelsDir();
// The shipped segmenter: $CAOA_SEGMENTER when set, else <source
// tree>/models/segmenter/segmenter.json.
std::string DefaultSegmenterPath();
// The SHA-256 of the segmenter model and the runner-up ratio: what decides its masks
// (AlignJobOptions::mask_settings).
std::string SegmenterSettings(const std::string& path, double runner_up_ratio);
// Masks from the built-in segmenter (segment/segment.h) for AlignJobOptions::segment. Each object
// carries the classifier's CategoryRanking with `runner_up_ratio` (scan_objects.h): its class and
// runners-up, redrawn by the aligner among the scan's candidate models' categories when they are
// known; instances it takes for no CAD object are fallbacks (ScanObject::fallback) for the scan's
// unclaimed model slots. Throws InputError for a bad model file or ratio.
std::function<ScanObjects(const ScanNetScene&)> LoadSegmenterMasks(
    const std::string& path, double runner_up_ratio = kDefaultRunnerUpRatio);

struct DemoOptions {
  std::string work_dir = "out/demo";  // World (cached), alignment outputs, score.
  std::string models_dir;             // "" = DefaultModelsDir().
  int num_objects = 10;               // Objects placed in the simulated room.
  uint64_t seed = 7;                  // Seed of the simulated scene.
  int num_threads = 0;
  std::string segmenter;  // When set, a second row with the built-in segmenter's masks.
  void Check() const;
};

struct DemoResult {
  BenchmarkResult benchmark;  // Ground-truth masks.
  std::string render_path;
  std::string table;  // Markdown (all nine classes).
  double simulate_seconds = 0.0, align_seconds = 0.0;
  bool world_cached = false;
};

// Generates (or reuses) the scene, aligns it with ground-truth masks, scores it.
DemoResult RunDemoJob(const DemoOptions& options);

int RunAlign(int argc, char** argv);
int RunDemo(int argc, char** argv);
int RunBenchmarkCommand(int argc, char** argv);
int RunEvalBoxes(int argc, char** argv);

}  // namespace caoa
