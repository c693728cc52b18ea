// `caoa align` over many scans: reads each scan and its masks, aligns it (SceneAligner), writes
// its outputs (outputs.h) and goes on past a scan that fails, reporting every failure at the end.
// Scans are sharded by their position in the sorted list (--shard i/N), so N processes write
// disjoint outputs into one folder.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "caoa/io/json.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/pipeline/aligner.h"
#include "caoa/pipeline/outputs.h"
#include "caoa/pipeline/scan_objects.h"
#include "caoa/util/shard.h"

namespace caoa {

enum class MaskSource {
  kGroundTruth,  // The scan's .aggregation.json + segs.
  kPredictions,  // <predictions_dir>/<scan>.txt in the ScanNet instance-prediction format.
  kSegmenter,    // The built-in segmenter (AlignJobOptions::segment).
};
MaskSource ParseMaskSource(const std::string& name);  // "gt" | "predicted" | "segmenter".
const char* MaskSourceName(MaskSource source);

// Largest scan `caoa align` takes by default: twice ScanNet's densest _vh_clean_2 mesh (about
// 1.5M vertices; a typical scene has 50k-300k). Reading costs about 200 bytes per vertex (the
// file, the parsed rows and the mesh with two faces per vertex), so the limit bounds a scan's
// reader memory to about 0.6 GB; docs/reliability.md ("Resource limits") has the measurements.
constexpr uint64_t kDefaultMaxScanVertices = 3'000'000;

struct AlignJobOptions {
  // Scans: ScanNet scene folders (<id>/<id>_vh_clean_2.ply, ...) or PLY files (mesh or point
  // cloud in metres; the id is the file name without "_vh_clean_2.ply" / ".ply").
  std::vector<std::string> scans;
  std::string library;     // CAD library root (ShapeNet layout).
  std::string models_dir;  // Weights (models/README.md).
  std::string out_dir;
  // The scans' CAD counts, when given, restrict retrieval to each scan's models: a Scan2CAD
  // cad_appearances.json, or annotations they are derived from as `caoa eval` does (a
  // full_annotations.json, one S2C-Completion per-scene file or a folder of them). A scan it lacks
  // is aligned against the whole library, with a warning (also in the summary).
  std::string cad_appearances;
  MaskSource masks = MaskSource::kGroundTruth;
  std::string predictions_dir;  // kPredictions.
  double min_confidence = 0.0;  // kPredictions: masks below it are skipped.
  // kSegmenter: instance masks of a scan (the exe layer binds the built-in segmenter here) and
  // what decides them (model hash, options), compared by --resume.
  std::function<ScanObjects(const ScanNetScene&)> segment;
  std::string mask_settings;
  AlignerOptions aligner;
  SceneOutputOptions outputs;
  Shard shard;
  // Keep scans whose alignment.json exists and records the same settings (ResultSettings, and
  // the scan's candidate models); a scan aligned with other settings is aligned again, with a
  // warning naming them.
  bool resume = false;
  // A scan with more mesh vertices is refused (recorded as that scan's failure) before its mesh
  // is read: see kDefaultMaxScanVertices.
  uint64_t max_scan_vertices = kDefaultMaxScanVertices;
  // Called with each scan's alignment once its outputs are written (not for scans kept by
  // --resume or failed ones), on the job's thread: how the Python bindings return the results.
  std::function<void(SceneAlignment&&)> on_scan_aligned;
  void Check() const;  // Throws InputError.
};

struct AlignJobReport {
  int scans = 0;  // Of this shard.
  int aligned_scans = 0, resumed_scans = 0;
  std::vector<std::pair<std::string, std::string>> failures;  // Scan -> reason.
  int objects_aligned = 0, objects_skipped = 0;
  double seconds = 0.0;
  double alignment_seconds = 0.0;  // SceneAligner::Align only (no I/O, no segmentation).
  double segmentation_seconds = 0.0;
  std::string summary_path;
  std::string Summary() const;  // Human-readable lines.
};

// The settings that decide a scan's result (method, masks, ablations, counts, library, weights,
// ...), written into each alignment.json as "settings" and compared by --resume.
Json ResultSettings(const AlignJobOptions& options);

// The CAD counts of --cad-appearances (see AlignJobOptions::cad_appearances). Throws InputError.
CadAppearances ReadCandidateAppearances(const std::string& path);

// A scan's candidate models from cad_appearances (null or an unknown scan: none), each key once
// per occurrence, the list SceneAligner::Align keeps every model's count with.
std::vector<std::string> CandidateModels(const CadAppearances* appearances,
                                         const std::string& scan_id);

// The scan folders below `dir` (every sub-folder holding <name>_vh_clean_2.ply), sorted.
std::vector<std::string> ListScanFolders(const std::string& dir);

// Command-line scan arguments: a scene folder or PLY file as it is, a folder of scene folders
// expanded into its scenes (ListScanFolders).
std::vector<std::string> ExpandScanPaths(const std::vector<std::string>& arguments);

// The scan id of a --scans entry: the folder name, or the PLY file name without
// "_vh_clean_2.ply" / ".ply".
std::string ScanIdOfInput(const std::string& path);

// A scan folder or PLY file as a scene. A PLY file named <id>_vh_clean_2.ply with the ScanNet
// segs or aggregation of <id> beside it is read with them, as its folder would be; another PLY
// file is a mesh only. Throws InputError, also for a mesh of more than `max_vertices` vertices
// (checked in the PLY header, before the data is read).
ScanNetScene ReadScanInput(const std::string& path,
                           uint64_t max_vertices = kDefaultMaxScanVertices);

// The scene's over-segmentation when it covers every vertex (a scan with segs), else null: what
// the built-in segmenter is given.
const Segmentation* OverSegmentationOf(const ScanNetScene& scene);

// Aligns every scan of the shard; writes <out>/summary[.<i>-of-<N>].json. Throws InputError only
// for problems that concern all scans (options, weights, library); a scan's own problems are
// recorded in failures.
AlignJobReport RunAlignJob(const AlignJobOptions& options);

}  // namespace caoa
