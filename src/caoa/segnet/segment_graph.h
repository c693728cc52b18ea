// The scan as a graph of over-segments, what the learned segmenter (learned_segmenter.h) merges:
// per segment its vertices, summary statistics and a fixed sample of its points; between
// segments the number of graph edges (mesh edges or k-NN edges) that join them. Torch-free.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "caoa/geometry/over_segmentation.h"
#include "caoa/geometry/types.h"
#include "caoa/io/scannet.h"

namespace caoa {

// Where the over-segments come from.
enum class SegmentSource {
  kAuto,  // The scan's segs file when given, else the mesh segmentation, else the k-NN one.
  kFile,  // The scan's segs file (InputError without one).
  kMesh,  // SegmentMesh on the mesh edges (InputError without faces).
  kKnn,   // SegmentPointCloud on the vertices (faces ignored).
};
const char* SegmentSourceName(SegmentSource source);
SegmentSource ParseSegmentSource(const std::string& name);  // Throws InputError.

struct SegmentGraphOptions {
  SegmentSource source = SegmentSource::kAuto;
  double mesh_k_threshold = 0.01;  // ScanNet's segmentator (the twin's segs files).
  int mesh_min_vertices = 20;
  PointSegmentationOptions knn;
  int samples_per_segment = 16;  // Points kept of each segment (all of a smaller one).
  void Check() const;            // Throws InputError.
};

// Running sums of a set of points (a segment or a union of segments).
struct ClusterStats {
  int64_t count = 0;
  Eigen::Vector3d sum_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_color = Eigen::Vector3d::Zero();
  double sum_abs_normal_z = 0.0;
  Aabb box;
  void Add(const ClusterStats& other);
  Eigen::Vector3d Centroid() const { return sum_position / std::max<int64_t>(count, 1); }
  Eigen::Vector3d MeanColor() const { return sum_color / std::max<int64_t>(count, 1); }
};

struct SegmentGraph {
  int num_vertices = 0;
  float floor_z = 0.0f;  // 1st percentile of the vertices' z (z is up in ScanNet scans).
  std::vector<std::vector<int>> segment_vertices;  // Ascending, segments by smallest vertex.
  std::vector<ClusterStats> stats;
  // Per segment its sample: position, normal turned to n_z >= 0, colour in [0, 1].
  std::vector<std::vector<Vector3f>> sample_position, sample_normal, sample_color;
  std::vector<SegmentEdge> edges;  // Between segment indices, a < b, with edge counts.
  int num_segments() const { return static_cast<int>(segment_vertices.size()); }
};

// Builds the graph. `colors` may be empty (grey). `file_segments` may be null. Throws InputError
// naming `scene_id` for an empty scan, non-finite points, a segmentation with another vertex
// count, or a source the scan cannot give.
SegmentGraph BuildSegmentGraph(const std::string& scene_id, const TriangleMesh& scan,
                               const Segmentation* file_segments,
                               const SegmentGraphOptions& options);

}  // namespace caoa
