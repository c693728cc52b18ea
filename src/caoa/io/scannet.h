// ScanNet v2 scene files: `<scene>.aggregation.json`, `<scene>_vh_clean_2.0.010000.segs.json`,
// `<scene>.txt` and `<scene>_vh_clean_2.ply`, and the per-vertex instances they define.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "caoa/geometry/types.h"

namespace caoa {

struct SegGroup {
  int id = 0;
  int object_id = 0;
  std::vector<int> segments;
  std::string label;
};

struct Aggregation {
  std::string scene_id;
  std::string app_id = "Aggregator.v1";
  std::vector<SegGroup> seg_groups;
};

Aggregation ReadAggregation(const std::string& path);
void WriteAggregation(const std::string& path, const Aggregation& aggregation);

// segIndices: the over-segmentation segment of every mesh vertex.
struct Segmentation {
  std::string scene_id;
  std::vector<int> seg_indices;
};
Segmentation ReadSegmentation(const std::string& path);
void WriteSegmentation(const std::string& path, const Segmentation& segmentation);

// `<scene>.txt`: "key = value" lines. The depth intrinsics and the optional axisAlignment.
struct SceneMeta {
  std::map<std::string, std::string> values;  // Every key, as written.
  std::optional<Eigen::Matrix4d> axis_alignment;
  int depth_width = 640;
  int depth_height = 480;
  double fx_depth = 571.623718;
  double fy_depth = 571.623718;
  double mx_depth = 319.5;
  double my_depth = 239.5;
  std::string scene_type;
};
SceneMeta ReadSceneMeta(const std::string& path);
void WriteSceneMeta(const std::string& path, const SceneMeta& meta);

// Instances defined by an aggregation over a segmentation.
struct ScanInstance {
  int seg_group_index = 0;  // Position in Aggregation::seg_groups.
  int object_id = 0;
  std::string label;
  // Position among the seg groups that are not stuff (wall / floor): the S2C-Completion
  // `scannet_instance_id`. -1 for stuff groups.
  int nostuff_index = -1;
  std::vector<int> vertices;
};

struct ScanInstances {
  std::vector<int> vertex_instance;  // Per vertex: index into `instances`, or -1.
  std::vector<ScanInstance> instances;
  // Segment ids that the aggregation lists but the segmentation does not have (sorted, once
  // each): a mismatched pair of files. BuildInstances warns naming the file and the ids.
  std::vector<int> unknown_segments;

  // The instance with this S2C-Completion scannet_instance_id, or nullptr (id -1 or unknown).
  const ScanInstance* FindByNostuffIndex(int scannet_instance_id) const;
};

// Raw labels treated as stuff when numbering instances for `scannet_instance_id`.
const std::set<std::string>& DefaultStuffLabels();

// Vertices whose segment is in a group get that group's instance (a later group overrides an
// earlier one, as ScanNet's own export scripts do). Throws InputError when a segment id is
// negative; segment ids the segmentation lacks are skipped with a warning (unknown_segments).
// `path_for_errors` names the aggregation file.
ScanInstances BuildInstances(const Aggregation& aggregation, const Segmentation& segmentation,
                             const std::string& path_for_errors,
                             const std::set<std::string>& stuff_labels = DefaultStuffLabels());

// A whole scene folder in the ScanNet layout: scans/<scene>/<scene>_vh_clean_2.ply etc.
struct ScanNetScene {
  std::string scene_id;
  TriangleMesh mesh;
  SceneMeta meta;
  Aggregation aggregation;
  Segmentation segmentation;
  ScanInstances instances;
};

struct ScanNetPaths {
  std::string mesh, segs, aggregation, meta;
  static ScanNetPaths ForScene(const std::string& scene_dir, const std::string& scene_id);
};

// Reads the mesh, the segs when present, the aggregation when present (it needs the segs; the segs
// alone are a ScanNet test scan: an over-segmentation without instances), the meta file when
// present. Throws InputError when the segmentation's vertex count differs from the mesh's or an
// aggregation has no segs.
ScanNetScene ReadScanNetScene(const std::string& scene_dir, const std::string& scene_id = "");

}  // namespace caoa
