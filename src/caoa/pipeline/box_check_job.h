// The job behind `caoa eval-boxes`: one annotated scan aligned with ground-truth masks in three
// variants (full CAOA, no completion, no refinement), each scored box by box (box_eval.h) against
// an S2C-Completion annotation; no CAD meshes of the annotation are needed.
#pragma once

#include <string>
#include <vector>

#include "caoa/pipeline/box_eval.h"

namespace caoa {

struct BoxCheckOptions {
  std::string scan;        // Scene folder (ScanNet layout, with aggregation).
  std::string annotation;  // S2C-Completion per-scene JSON.
  std::string library;     // CAD library root.
  std::string models_dir;  // Weights folder.
  std::string out_dir;     // Each variant's outputs, the embedding cache and boxes.md.
  int num_threads = 0;
};

struct BoxCheckVariant {
  std::string name;  // "CAOA (w/ CAPCM+SEM)", ...
  BoxEvaluation boxes;
};

struct BoxCheckReport {
  std::vector<BoxCheckVariant> variants;
  std::string report_path;  // <out>/boxes.md: every variant's table and render.
};

BoxCheckReport RunBoxCheckJob(const BoxCheckOptions& options);

}  // namespace caoa
