// The ScanNet twin world (`caoa simulate --world twin`, docs/twin-world.md): for every real
// Scan2CAD layout (S2C-Completion per-scene file), a simulated scan of that layout. The real CAD
// models (a caoa library, e.g. the real pool of docs/real-cad-pool.md) stand at their real 9-DoF
// poses in the raw ScanNet frame of the scan (inverse of the scan's `trs`); a room is fitted
// around them (an oriented rectangle around the models' footprints, floor at their lowest
// bottom, doors and windows where no model stands), clutter without a CAD model is added at
// the rate measured on the real scene0000_00 (scripts/twin_clutter_rate.py), the room is scanned
// by the simulated hand-held scanner (scanner.h) and over-segmented as ScanNet's Segmentator does,
// segments crossing object borders; the aggregation groups segments by the majority ground-truth
// instance of their vertices. Output: the ScanNet layout of world.h under the real scan id, with
// the real S2C file copied as the annotation and the aggregation ordered so that its
// `scannet_instance_id` rule (the k-th segGroup after dropping wall and floor) finds each model's
// twin instance.
//
//   <out>/scans/<scan>/...                            as world.h
//   <out>/s2c_completion/per_scene/<file>             the real file, copied byte for byte
//   <out>/twin_records/<scan>.json                    done or skipped (reason), counts
//   <out>/scan2cad/{full_annotations,cad_appearances}.json, world.json  (once every scan is done)
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "caoa/io/cad_library.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/sim/room.h"
#include "caoa/sim/scanner.h"
#include "caoa/util/shard.h"

namespace caoa {

// Clutter: ScanNet instances that have no Scan2CAD model. Measured on scene0000_00 by
// scripts/twin_clutter_rate.py: 21 such instances (besides door and window) for 27 S2C models;
// their sizes are TwinClutterShapes().
struct TwinClutterOptions {
  double per_model = 0.78;        // Clutter instances per CAD model of the layout.
  double on_support_share = 0.6;  // Small clutter on a table / cabinet / shelf top, else floor.
  double size_jitter = 0.2;       // Each size is scaled by U(1 - j, 1 + j).
  int max_attempts = 30;          // Placement tries per clutter object (a new shape every 10).
  void Check() const;
};

// One measured kind of clutter: its raw ScanNet label and its footprint (long, short side) and
// height in metres, as the smallest-area rectangle of the real instance's vertices.
struct TwinClutterShape {
  const char* label;
  double long_m, short_m, height_m;
};
const std::vector<TwinClutterShape>& TwinClutterShapes();

// How each scanned object deviates from its annotation, as a real object deviates from its
// Scan2CAD alignment (a retrieved CAD of a similar shape, posed by hand); the annotation stays the
// real file, only the scanned geometry changes. The first way (off by default): a random turn
// about the vertical, horizontal shift and per-axis scale, about the bottom centre of its box.
//
// The second way a real object differs from its annotation is its shape: the annotated CAD is the
// most similar ShapeNet model, not the object. With `similar_model_share` > 0, that share of the
// objects is scanned as another library model of the same synset, one of the
// `similar_model_candidates` whose box proportions are closest to the annotated one, stretched into
// the annotated box (the CAD frame box of the real file), so that the scan shows a similar shape of
// the annotated size in the annotated place: the masks then lie off the annotated CAD where the
// shapes differ, as the real ones do.
struct TwinDeviationOptions {
  double translation_sigma_m = 0.0;
  double yaw_sigma_deg = 0.0;
  double scale_sigma = 0.0;  // Of the log of each axis' scale.
  // Defaults: calibrated on the real scene0000_00 against its twin with `caoa scan-stats` and
  // scripts/twin_vs_real.sh (docs/twin-world.md, "Measured against the real scan").
  double similar_model_share = 0.2;
  int similar_model_candidates = 5;
  // The third: the scanned surface is the CAD's bent by a smooth random displacement field (a sum
  // of `surface_waves` plane waves of wavelength about `surface_wavelength_m` with random
  // directions), `surface_sigma_m` standard deviation per axis (metres, 0 = off): the real object
  // bulges and sags where its CAD does not, and the fused surface drifts by centimetres.
  double surface_sigma_m = 0.03;
  double surface_wavelength_m = 0.5;
  int surface_waves = 6;
  bool Enabled() const {
    return translation_sigma_m > 0 || yaw_sigma_deg > 0 || scale_sigma > 0 ||
           similar_model_share > 0 || surface_sigma_m > 0;
  }
  bool MovesPlacement() const {
    return translation_sigma_m > 0 || yaw_sigma_deg > 0 || scale_sigma > 0;
  }
  // Every deviation off: the scanned objects are exactly the annotated CAD models.
  static TwinDeviationOptions Off();
  void Check() const;
};

struct TwinWorldOptions {
  std::string out_dir;
  std::string library_dir;  // A caoa CAD library with an index (the models of the layouts).
  std::string s2c_dir;      // Real S2C-Completion per-scene files.
  // ScanNet split lists (scannetv2_train.txt, scannetv2_val.txt); "" = <s2c_dir>/../../scannet/meta
  // (the layout of ../shared/data/real).
  std::string scannet_meta_dir;
  std::string split = "val";       // "train", "val" or "all" (every file of s2c_dir).
  std::vector<std::string> scans;  // When not empty: exactly these scan ids (split ignored).
  Shard shard;
  bool resume = false;   // Keep scans already done (their record exists).
  bool dry_run = false;  // Layouts only (no mesh loaded, no scan, nothing written but a summary).
  uint64_t seed = 4004;  // Scan s uses DeriveSeed(seed, "twin:" + s).
  // The room.
  double wall_padding_m = 0.05;      // Walls this far beyond the outermost model footprint.
  double min_room_side_m = 3.0;      // Rooms are at least this wide (grown about their centre).
  double max_room_side_m = 20.0;     // Larger fitted rooms are skipped (degenerate layout).
  double ceiling_height_m = 2.5;     // Above the floor (or 0.1 m above the highest model).
  double ceiling_probability = 0.3;  // Real scans rarely capture the ceiling (RoomOptions).
  double window_probability = 0.45;  // Per free wall (RoomOptions' rooms).
  // A segment goes to the object (not wall / floor / ceiling) holding the most of its vertices
  // when that object holds at least this share of them, else to its majority instance
  // (1 = majority only). Calibrated on the real scene0000_00 (docs/twin-world.md).
  double object_segment_share = 1.0;
  TwinClutterOptions clutter;
  TwinDeviationOptions deviation;
  // The scan: ScanOptions with the twin's defaults (TwinScanDefaults()); the frame count grows
  // with the floor area: frames_per_m2 * area, within [min_frames, max_frames].
  ScanOptions scan;
  double frames_per_m2 = 3.0;
  int min_frames = 90;
  int max_frames = 200;
  TwinWorldOptions();
  void Check() const;  // Throws InputError on bad options.
};

// ScanOptions of the twin: vertex spacing 3.5 cm (ScanNet's 534 vertices per m^2 of
// scene0000_00), camera held at 1.35-1.65 m.
ScanOptions TwinScanDefaults();

// The ids of the scans a run covers, sorted: options.scans, or the S2C files of the split.
std::vector<std::string> SelectTwinScans(const TwinWorldOptions& options);

// The layout of one real scan, in the room frame (RoomLayout: +Z up, floor at z = 0, walls on
// the axes), `raw_from_room` taking it to the raw ScanNet frame.
struct TwinLayout {
  std::string scan_id;
  std::string skip_reason;       // Empty when the layout is usable.
  ScanAnnotation real;           // The real annotation.
  RoomLayout room;               // objects: the real models first (in file order), then clutter.
  std::vector<CadModel> models;  // One per real model (boxes; meshes once loaded).
  std::vector<std::string> model_obj_paths;  // Their library meshes.
  // Per real model: the library model scanned in its place ("" = itself; TwinDeviationOptions),
  // with that model's box (CAD frame) to stretch into the annotated one.
  std::vector<std::string> scanned_obj_paths;
  std::vector<Vector3f> scanned_box_half, scanned_box_center;
  int similar_models = 0;  // Real models scanned as a similar model.
  Eigen::Matrix4d raw_from_room = Eigen::Matrix4d::Identity();
  int num_models = 0;       // Real models (= room.objects that are annotated).
  int clutter_planned = 0;  // Clutter objects drawn; room.objects holds those that fit.
  int ids_needed = 0;       // max scannet_instance_id + 1 in the real file.
};

// Reads the real file and fits the room (no mesh is loaded: `index` gives the model boxes).
// Degenerate layouts come back with a skip_reason: "unreadable S2C file", "no models",
// "non-finite pose", "degenerate scale", "missing library model", "room too large".
TwinLayout BuildTwinLayout(const std::string& s2c_path,
                           const std::map<std::string, CadLibraryEntry>& index,
                           const TwinWorldOptions& options, uint64_t seed);

// One twin scan, in memory (GenerateTwinWorld writes it; tests inspect it).
struct TwinScene {
  TwinLayout layout;
  SceneGeometry geometry;  // Room frame.
  SimulatedScan scan;      // Raw frame; seg_indices without the instance constraint.
  Aggregation aggregation;
  Segmentation segmentation;
  SceneMeta meta;
  // Per real model: its instance in `geometry` and the aggregation group the S2C rule finds
  // for its scannet_instance_id (-1 without an id).
  std::vector<int> model_instance;
  std::vector<int> model_group;
  int empty_groups = 0;  // Groups without segments (a model with an id that the scan missed).
};
// Loads the models' meshes (layout.models) and scans the room.
TwinScene SimulateTwinScene(TwinLayout layout, const TwinWorldOptions& options, uint64_t seed);

struct TwinScanSummary {
  std::string scan_id;
  std::string skip_reason;  // Empty: built.
  bool kept = false;        // Done by an earlier run (--resume).
  int models = 0, clutter = 0, vertices = 0, segments = 0, groups = 0;
  int clutter_planned = 0, ids_needed = 0, similar_models = 0;  // TwinLayout's.
  int empty_groups = 0;                                         // TwinScene's.
  double room_width_m = 0, room_depth_m = 0;
  double seconds = 0;      // Wall clock.
  double cpu_seconds = 0;  // CPU time of the process over the scan (all threads).
};

struct TwinWorldReport {
  std::vector<TwinScanSummary> scans;      // This shard's.
  std::map<std::string, int> skip_counts;  // This shard's, by reason.
  bool finalized = false;  // Every scan of the run (all shards) done: annotations merged.
  int finalized_scans = 0;
};

// Builds (or, with dry_run, only lays out) this shard's scans. Deterministic: the same bytes
// whatever the sharding. Progress with rate and ETA on stderr. A degenerate layout or a scan
// that fails is recorded with its reason and skipped, never a stop.
TwinWorldReport GenerateTwinWorld(const TwinWorldOptions& options);

}  // namespace caoa
