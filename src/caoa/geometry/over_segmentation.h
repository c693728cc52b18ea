// Graph-based over-segmentation (Felzenszwalb-Huttenlocher) of a scan's surface: ScanNet's
// segmentator on a mesh (the `_vh_clean_2.0.010000.segs.json` files), and the same rule on a
// k-nearest-neighbour graph for a scan that is a point cloud (no faces).
#pragma once

#include <vector>

#include "caoa/geometry/types.h"

namespace caoa {

// Area-weighted unit vertex normals of a mesh (zero for a vertex no face uses).
Points MeshVertexNormals(const TriangleMesh& mesh);

// ScanNet-style over-segmentation of a mesh: a Felzenszwalb-Huttenlocher graph segmentation of
// the mesh edges weighted by the difference of the vertex normals (threshold `k_threshold`), then
// segments smaller than `min_vertices` merged into neighbours. With `vertex_instance` (empty or
// one per vertex), no segment joins vertices of different instances, so that unions of segments
// reproduce the instances exactly. Returns per vertex a segment id (a vertex index).
std::vector<int> SegmentMesh(const TriangleMesh& mesh, const std::vector<int>& vertex_instance,
                             double k_threshold, int min_vertices);

struct PointSegmentationOptions {
  int neighbors = 8;          // Edges to the k nearest points of each point ...
  double max_edge_m = 0.06;   // ... no longer than this (gaps stay gaps).
  int normal_neighbors = 16;  // Points of the PCA normal (geometry/normals.h).
  double k_threshold = 0.01;  // As SegmentMesh (ScanNet's kThresh).
  int min_vertices = 20;      // As SegmentMesh (ScanNet's segMinVerts).
  void Check() const;         // Throws caoa::Error.
};

// The same segmentation on a point cloud: the graph is the symmetric k-nearest-neighbour graph,
// the normals are PCA normals (unoriented: an edge weighs 1 - |cos| of its normals, and convexity
// is judged with the second normal turned towards the first). Returns per point a segment id (a
// point index). Deterministic. Throws caoa::Error for non-finite points.
// `edges` and `normals` (may be null) receive the k-NN graph (KnnEdges) and the PCA normals.
std::vector<int> SegmentPointCloud(const Points& points, const PointSegmentationOptions& options,
                                   std::vector<std::pair<int, int>>* edges = nullptr,
                                   Points* normals = nullptr);

// The edges of a segmentation's adjacency: for every pair of segments (by their ids, a < b) the
// number of graph edges between them. `edges` are vertex pairs (mesh edges or k-NN edges).
struct SegmentEdge {
  int a = 0, b = 0;
  int count = 0;
};
std::vector<SegmentEdge> SegmentAdjacency(const std::vector<int>& vertex_segment,
                                          const std::vector<std::pair<int, int>>& edges);

// Each undirected edge of a mesh once (a < b), sorted.
std::vector<std::pair<int, int>> MeshEdges(const TriangleMesh& mesh);
// The symmetric k-NN graph of the options (a < b), sorted.
std::vector<std::pair<int, int>> KnnEdges(const Points& points, int neighbors, double max_edge_m);

}  // namespace caoa
