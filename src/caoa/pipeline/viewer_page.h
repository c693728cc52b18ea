// `caoa view`: one self-contained HTML page per aligned scan of a `caoa align` result
// (docs/viewer.md). A page holds the scan mesh (decimated for the browser, vertex colours), every
// aligned CAD model at its pose, the CAPCM completion points, the context boxes and, with an
// annotation, the annotated models as wireframes and each object's benchmark errors against the
// thresholds (pass / fail); a layer toggle each, and a click on a model shows its panel. The
// page's program is web/viewer.js with three.js, compiled into the binary (viewer_script.h): the
// page needs no network and opens from file://.
//
// The page's data, in <script id="caoa-data" type="application/json"> ("format":
// "caoa-viewer-1"): scan_id, method, masks, thresholds {translation_m, rotation_deg,
// scale_percent}; scan (null without --scan): vertices, faces, colors, num_vertices, num_faces,
// original_vertices, original_faces; objects[] in CSV row order: row, instance_id, label,
// category, catid_cad, id_cad, sym, fallback, color [r, g, b] (PaletteColor(row), as render.png),
// scores {...}, model (its key), has_mesh (the library has it), matrix (scan_from_cad, 16
// numbers column-major), completion (null without one), context_box {corners, source: "mask" |
// "model"} (null without context), truth (null without an annotation or a model of its class; else
// model_index, model, counted, errors {translation_m, rotation_deg, scale_percent}, pass
// {translation, rotation, scale}); ground_truth (null without an annotation): aligned, models[]
// {model_index, model, category, sym, aligned, prediction_row, matrix, has_mesh, box_corners when
// it has none}; models {key: {vertices, faces}}: each shown mesh once, in its CAD frame. Geometry
// is base64 of little-endian arrays: float32 xyz (scan frame, metres), uint32 triangle indices,
// uint8 sRGB colours; box corners are 8 xyz (x varies fastest, then y, then z).
#pragma once

#include <string>
#include <vector>

#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/geometry/types.h"
#include "caoa/io/scan2cad.h"
#include "caoa/pipeline/aligner.h"
#include "caoa/pipeline/cad_pool.h"

namespace caoa {

struct ViewJobOptions {
  // A `caoa align` output folder: scans/<id>/alignment.json (+ completed/), predictions/<id>.csv,
  // summary.json.
  std::string result_dir;
  // Scan folders or PLY files as `caoa align --scans` takes them (a folder of scene folders is
  // expanded); a page for each. Empty: a page for every scan of the result, without scan meshes.
  std::vector<std::string> scans;
  // CAD library root; "" = the library named in the result's summary.json ("settings").
  std::string library;
  // Scan2CAD full_annotations.json, an S2C-Completion per-scene file or a folder of them; "" =
  // none (no ground truth, no errors). A scan it lacks gets a page without them and a warning.
  std::string annotation;
  std::string out_dir;  // "" = <result_dir>/view. Pages are <out_dir>/<scan>.html.
  // Scan meshes with more triangles are decimated by vertex clustering (Open3D), with a cell
  // grown until at most this many remain (a 3 MB page for the real scene0000_00 at 150k).
  int max_scan_faces = 150000;
  BenchmarkOptions thresholds;  // Pass / fail: 20 cm, 20 deg, 20 % (the benchmark's).
  void Check() const;           // Throws InputError naming the option or file.
};

struct ViewerPage {
  std::string scan_id, path;
  int objects = 0;
  bool has_scan = false;
  int scan_faces = 0, scan_original_faces = 0;
  bool has_ground_truth = false;
  int ground_truth_models = 0, ground_truth_aligned = 0;
  size_t bytes = 0;
};

struct ViewJobReport {
  std::vector<ViewerPage> pages;
  std::vector<std::string> warnings;
  std::string Summary() const;  // One line per page, then the warnings.
};

// Writes the pages (each atomically: a failure leaves no page half-written). Everything a page
// needs is read and checked before it is written; a missing or malformed alignment.json,
// prediction CSV, completion, scan or annotation throws InputError naming the file. Throws
// caoa::Error when this binary was built without the viewer's script (viewer_script.h).
ViewJobReport RunViewJob(const ViewJobOptions& options);

// The alignment.json that `caoa align` writes (outputs.h), read back: the objects with their
// poses, scores and models (not their completions: completed/instance_<id>.ply). `method` and
// `settings_json` (the "settings" object as JSON text, "" when absent) when not null.
SceneAlignment ReadSceneAlignmentJson(const std::string& path, std::string* method = nullptr,
                                      std::string* settings_json = nullptr);

// The page's data (the JSON described above) of one scan. `scan_path` "" = no scan mesh;
// `annotation` null = no ground truth.
std::string ViewerSceneJson(const std::string& result_dir, const std::string& scan_id,
                            const std::string& scan_path, CadPool& library,
                            const ScanAnnotation* annotation, const ViewJobOptions& options,
                            ViewerPage* page = nullptr);

// The HTML page: `data_json` and `script` inlined (a "</" in the data is escaped).
std::string ViewerPageHtml(const std::string& title, const std::string& data_json,
                           const std::string& script);

// A mesh with at most `max_faces` triangles: the mesh itself when it has no more, else Open3D's
// vertex clustering (colours averaged) with the smallest cell, grown by 25 % steps from the
// size that would give `max_faces` on a regular grid, that brings it under. A mesh without
// faces (a point cloud) keeps every k-th vertex.
TriangleMesh DecimateForBrowser(const TriangleMesh& mesh, int max_faces);

}  // namespace caoa
