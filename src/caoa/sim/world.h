// The simulated world: CAD library + rooms + scans, written in the real ScanNet / Scan2CAD /
// ShapeNet / S2C-Completion layouts so that every later command runs unchanged on real data:
//
//   <out>/shapenet/<synset>/<id>/models/model_normalized.obj   (+ caoa_library.json index)
//   <out>/scans/<scene>/<scene>_vh_clean_2.ply                  mesh, float xyz + uchar rgba
//   <out>/scans/<scene>/<scene>_vh_clean_2.0.010000.segs.json   over-segmentation
//   <out>/scans/<scene>/<scene>.aggregation.json                instances (walls, floor too)
//   <out>/scans/<scene>/<scene>.txt                             intrinsics, axisAlignment
//   <out>/s2c_completion/per_scene/s2c_v2_completion_<scene>.json  Scan2CAD + instance ids
//   <out>/scan2cad/full_annotations.json, cad_appearances.json  (FinalizeWorld)
//   <out>/world.json                                            options, seeds, statistics
//
// Frames as in ScanNet + Scan2CAD: each scan's raw frame is Z up with an arbitrary yaw and offset
// (the `.txt` axisAlignment maps it to the room's axes), the Scan2CAD world is the raw frame
// turned Y up (world_from_scan = T * Rx(-90 deg), like the real files), and models are placed in
// that world (world_from_cad).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "caoa/io/scannet.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/sim/room.h"
#include "caoa/sim/scanner.h"
#include "caoa/util/shard.h"

namespace caoa {

struct WorldOptions {
  std::string out_dir;
  std::string name = "custom";   // Recorded in world.json.
  int num_scenes = 1;
  int first_scene_index = 0;     // Scenes are scene%04d_00 from this index on.
  uint64_t seed = 1;             // Seeds every scene: scene k uses DeriveSeed(seed, "scene", k).
  // Which CAD library split furnishes the rooms: "train", "test" or "all".
  std::string cad_split = "train";
  Shard shard;
  CadLibraryOptions library;     // The library is the same for every world of one library seed.
  RoomOptions room;
  ScanOptions scan;
  // Share of annotated objects whose annotation is not matched to their ScanNet instance
  // (scannet_instance_id -1; the instance itself is still in the aggregation): the real
  // S2C-Completion has 11,145 of 14,218 models with an instance id (22% without).
  double missing_instance_probability = 0.22;
  // Objects with fewer fused vertices than this are unobserved: no instance, no annotation.
  int min_instance_vertices = 40;
  bool write_library = true;     // Only shard 0 writes it (all shards generate it in memory).
  // Keep scenes that are already complete (their S2C-Completion file, written last, exists).
  bool resume = false;
  void Check() const;            // Throws InputError on bad options.
};

// The documented named worlds (fixed seeds, scene ranges and CAD splits):
//   "train": 150 scenes scene0000_00 .. scene0149_00, seed 1001, CAD train split
//   "val":   100 scenes scene1000_00 .. scene1099_00, seed 2002, CAD test split
//   "tiny":  3 scenes scene9000_00 .. scene9002_00, seed 3003, small library (tests, demo)
WorldOptions NamedWorld(const std::string& name, const std::string& out_dir);

struct SceneSummary {
  std::string scene_id;
  std::string room_type;
  int annotated_objects = 0;     // In the Scan2CAD annotation (observed).
  int placed_objects = 0;        // Annotated + clutter placed in the room.
  int vertices = 0;
  int faces = 0;
  double seconds = 0.0;
};

// Generates the library (written by shard 0) and the shard's scenes. Deterministic: the same
// options give the same bytes, whatever the sharding. Shows progress on stderr.
std::vector<SceneSummary> GenerateWorld(const WorldOptions& options);

// Merges the per-scene S2C-Completion files under `out_dir` into scan2cad/full_annotations.json
// and scan2cad/cad_appearances.json (run once after all shards finished). Returns the scan count.
int FinalizeWorld(const std::string& out_dir);

// One scene, in memory (used by GenerateWorld and by tests).
struct SimulatedScene {
  std::string scene_id;
  RoomLayout layout;
  SimulatedScan scan;                    // In the raw scan frame.
  Eigen::Matrix4d raw_from_room = Eigen::Matrix4d::Identity();
  ScanAnnotation annotation;             // S2C-Completion style, with scannet_instance_id.
  Aggregation aggregation;
  Segmentation segmentation;
  SceneMeta meta;
};
SimulatedScene SimulateScene(const std::string& scene_id, const std::vector<CadModel>& library,
                             const WorldOptions& options, uint64_t scene_seed);
void WriteSimulatedScene(const std::string& out_dir, const SimulatedScene& scene);

// The library models of one split ("train", "test", "all").
std::vector<CadModel> SelectSplit(const std::vector<CadModel>& library, const std::string& split);

}  // namespace caoa
