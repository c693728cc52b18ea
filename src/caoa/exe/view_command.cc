#include "caoa/exe/view_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>

#include "caoa/exe/commands.h"
#include "caoa/pipeline/viewer_page.h"

namespace caoa {

int RunView(int argc, char** argv) {
  ViewJobOptions options;
  CLI::App app(
      "Write one self-contained HTML page per scan of a `caoa align` result: the scan, the "
      "aligned CAD models, completions, context boxes and, with --annotation, the ground truth "
      "and each object's benchmark errors (three.js inside; opens from file://)",
      "caoa view");
  app.add_option("--result", options.result_dir, "`caoa align` output folder")->required();
  app.add_option("--scan,--scans", options.scans,
                 "scan folders or PLY files as `caoa align --scans` takes them (none: a page for "
                 "every scan of the result, without scan meshes)");
  app.add_option("--library", options.library,
                 "CAD library root (default: the one in the result's summary.json)");
  app.add_option("--annotation", options.annotation,
                 "ground truth: S2C-Completion per-scene file, a folder of them, or a Scan2CAD "
                 "full_annotations.json");
  app.add_option("--out", options.out_dir, "folder of the pages (default: <result>/view)");
  app.add_option("--max-scan-faces", options.max_scan_faces,
                 "scan meshes with more triangles are decimated (vertex clustering)");
  app.add_option("--max-translation", options.thresholds.max_translation_m,
                 "pass / fail threshold, metres");
  app.add_option("--max-rotation", options.thresholds.max_rotation_deg,
                 "pass / fail threshold, degrees (modulo the model's symmetry)");
  app.add_option("--max-scale", options.thresholds.max_scale_percent,
                 "pass / fail threshold, percent");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  const ViewJobReport report = RunViewJob(options);
  std::printf("%s", report.Summary().c_str());
  return 0;
}

}  // namespace caoa
