// The S2C-Completion dataset builder: one CompletionSample per (CAD annotation, scan instance)
// pair of a set of ScanNet-layout scans with S2C-Completion / Scan2CAD annotations.
//
// Per pair (CAOA paper, "Context-Aware Setting" and "S2C-Completion dataset"):
//   object  = the instance's mesh vertices (raw scan frame);
//   context = every scan vertex inside the object's axis-aligned box grown by R_ctxt on every
//             dimension (Dim_ctxt = Dim_obj + R_ctxt, Aabb::GrownBy), minus the object's own
//             vertices;
//   target  = N points sampled uniformly on the CAD surface posed by
//             scan_from_cad = inverse(world_from_scan) * world_from_cad;
//   pose, category, symmetry, and a split chosen per ScanNet scene (all scans sceneXXXX_* of
//   one room share it) in the paper's proportions (1,864 of 8,535 pairs = 21.8% test).
// The instance comes from the annotation's scannet_instance_id (use_truth_ids) or from the
// geometric association (association.h).
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "caoa/dataset/association.h"
#include "caoa/dataset/sample.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/util/shard.h"

namespace caoa {

// Share of test pairs in the released S2C-Completion (1,864 of 8,535).
constexpr double kS2cTestFraction = 1864.0 / 8535.0;

struct S2cBuildOptions {
  std::string scans_dir;  // Folder of ScanNet scene folders (<world>/scans).
  // Folder of S2C-Completion per-scene JSON files, or a Scan2CAD full_annotations.json.
  std::string annotations;
  std::string cad_root;           // CAD library in the ShapeNet layout (<world>/shapenet).
  std::string out_dir;            // The dataset folder (created).
  std::string name = "s2c";       // Dataset file names: <name>.<i>-of-<N>.*
  float context_radius_m = 1.0f;  // R_ctxt; the paper found 100 cm best.
  int target_points = 16384;      // N, points on the posed CAD surface.
  uint64_t seed = 2024;           // Splits and target sampling.
  double test_fraction = kS2cTestFraction;
  Shard shard;          // Scene k (sorted by id) belongs to shard k mod N.
  bool resume = false;  // Keep a complete shard built with the same options.
  // Trust the annotation's scannet_instance_id; false: run the association (association.h).
  bool use_truth_ids = true;
  AssociationOptions association;
  std::vector<std::string> only_scenes;  // When not empty, only these scans.
  int min_object_points = 3;             // Instances with fewer points are skipped.
  void Check() const;                    // Throws InputError.
};

struct S2cBuildReport {
  int scenes = 0;                              // Scans of this shard.
  int models = 0;                              // Annotated CAD models in them.
  int pairs = 0;                               // Samples written.
  std::map<std::string, int> skipped;          // Reason -> models: "flat_scale" (one scale
                                               // component ~0, IsFlatModel), "no_instance",
                                               // "instance_not_found", "too_few_points",
                                               // "cad_missing", "cad_unreadable", "degenerate_cad",
                                               // "scene_missing".
  // Names of what was skipped, also in the manifest (the log has one warning for each list):
  std::vector<std::string> flat_models;    // "<scan> model <index> (<catid>_<id>)".
  std::vector<std::string> missing_scenes;  // Scans without a folder in scans_dir.
  std::set<std::string> missing_cads;      // "<catid>_<id>" of models not in the library.
  std::map<std::string, int> pairs_per_split;  // "train" / "test".
  std::map<std::string, int> scenes_per_split;
  int ambiguous = 0;               // Pairs whose association was flagged ambiguous.
  bool truth_known = false;        // The annotations carry scannet_instance_id.
  AssociationMetrics association;  // Association vs truth (when run and truth_known).
  bool resumed = false;            // A complete shard was found and kept.
  std::string binary_path;
  std::string manifest_path;
  double seconds = 0.0;

  std::string ToJson() const;   // The manifest's "report".
  std::string Summary() const;  // Human-readable lines (an empty dataset says so).
};

// Builds the shard's samples and writes them (storage.h). Shows progress over the scenes. Models
// that cannot give a sample are skipped and counted by reason; flat models, scans without a
// folder and CAD models missing from the library get one warning each (counted, with names), and
// a shard without any pair one "empty dataset" warning.
S2cBuildReport BuildS2cDataset(const S2cBuildOptions& options);

// The ScanNet room of a scan: "scene0012_02" -> "scene0012" (other ids are their own room).
std::string RoomOfScan(const std::string& scan_id);

// Split of every scan: rooms are taken in an order shuffled by `seed`, and put in the test split
// until it holds `test_fraction` of the weight (a room's weight: its scans' annotated models with
// an instance, or all models when none has one), then in train. Depends only on the annotation
// list, so every shard computes the same split.
std::map<std::string, std::string> SplitScansByRoom(const std::vector<ScanAnnotation>& scans,
                                                    double test_fraction, uint64_t seed);

// Context of an object: indices of the scan points inside Aabb(object).GrownBy(radius) that are
// not object points (`is_object[v]`).
std::vector<int> ContextIndices(const Points& scan_points, const std::vector<bool>& is_object,
                                const Aabb& object_box, float context_radius_m);

// One sample ("<scan>/<model index>") from a scene, an annotated model, its instance (index into
// scene.instances.instances), the model's CAD mesh (CAD frame) and the scan's split. Uses
// options.context_radius_m, target_points and seed. Throws caoa::Error when the instance has
// fewer than 3 points or the mesh has no area.
CompletionSample MakeS2cSample(const ScanNetScene& scene, const ScanAnnotation& annotation,
                               int model_index, int instance_index, const TriangleMesh& cad_mesh,
                               const std::string& split, const S2cBuildOptions& options);

}  // namespace caoa
