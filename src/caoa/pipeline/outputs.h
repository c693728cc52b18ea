// What `caoa align` writes for one scan, every file atomically (temporary name + rename):
//   <out>/predictions/<scan>.csv          Scan2CAD benchmark prediction CSV (the public evaluator's
//                                         input; `caoa eval --predictions <out>/predictions`)
//   <out>/scans/<scan>/alignment.json     every object: category, CAD id, 9-DoF poses, scores,
//                                         point counts; skipped masks with reasons; stage timings
//   <out>/scans/<scan>/completed/instance_<id>.ply   CAPCM completions (scan frame)
//   <out>/scans/<scan>/aligned_cad.ply    the posed CAD models merged into one mesh, coloured by
//                                         object
//   <out>/scans/<scan>/render.png         scan | completions | aligned CAD models over the scan,
//                                         a picture per object and a legend (colour, CSV row)
#pragma once

#include <string>

#include "caoa/geometry/types.h"
#include "caoa/io/json.h"
#include "caoa/pipeline/aligner.h"
#include "caoa/pipeline/cad_pool.h"
#include "caoa/render/image.h"

namespace caoa {

struct SceneOutputOptions {
  bool write_completions = true;
  bool write_scene_mesh = true;
  bool write_render = true;
  int render_width = 640;  // Per panel; height is 3/4 of it.
  // What decided the result (ResultSettings, align_job.h), written into alignment.json as
  // "settings" when not null (`caoa align --resume` compares it).
  Json settings;
};

struct SceneOutputPaths {
  std::string csv, json, scene_mesh, render;
};

SceneOutputPaths WriteSceneAlignment(const std::string& out_dir, const SceneAlignment& alignment,
                                     const TriangleMesh& scan_mesh, CadPool& library,
                                     const std::string& method,
                                     const SceneOutputOptions& options = {});

// The posed CAD models of a scene as one mesh with per-object vertex colours (PaletteColor).
TriangleMesh MergeAlignedModels(const SceneAlignment& alignment, CadPool& library);

// Three panels filled by the room: the scan (its colours, or grey), the scan in grey with the
// completions in colour, and the scan in grey with the aligned CAD models coloured by object;
// below them a strip with one picture per object (its posed model and the scan points inside its
// box, captioned "#<CSV row> <category>") and a legend linking each colour to the object's CSV
// row, instance id, category and model. Object i (CSV row i) has PaletteColor(i).
Image RenderSceneAlignment(const SceneAlignment& alignment, const TriangleMesh& scan_mesh,
                           CadPool& library, int panel_width = 640);

// The alignment.json document (also used by tests); `settings` as in SceneOutputOptions.
std::string SceneAlignmentJson(const SceneAlignment& alignment, const std::string& method,
                               const Json& settings = Json());

}  // namespace caoa
