#include "caoa/segnet/segment_graph.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "caoa/util/check.h"

namespace caoa {

const char* SegmentSourceName(SegmentSource source) {
  switch (source) {
    case SegmentSource::kAuto:
      return "auto";
    case SegmentSource::kFile:
      return "file";
    case SegmentSource::kMesh:
      return "mesh";
    case SegmentSource::kKnn:
      return "knn";
  }
  return "auto";
}

SegmentSource ParseSegmentSource(const std::string& name) {
  for (SegmentSource s :
       {SegmentSource::kAuto, SegmentSource::kFile, SegmentSource::kMesh, SegmentSource::kKnn}) {
    if (name == SegmentSourceName(s)) return s;
  }
  throw InputError("--segments", "'" + name + "' is not one of auto, file, mesh, knn");
}

void SegmentGraphOptions::Check() const {
  CAOA_CHECK_INPUT(mesh_k_threshold >= 0.0, "mesh_k_threshold", "must be >= 0");
  CAOA_CHECK_INPUT(mesh_min_vertices >= 1, "mesh_min_vertices", "must be >= 1");
  CAOA_CHECK_INPUT(samples_per_segment >= 1 && samples_per_segment <= 4096, "samples_per_segment",
                   "must be in [1, 4096]");
  CAOA_CHECK_INPUT(knn.neighbors >= 1 && knn.max_edge_m > 0 && knn.normal_neighbors >= 3 &&
                       knn.k_threshold >= 0 && knn.min_vertices >= 1,
                   "knn", "bad k-NN segmentation options");
}

void ClusterStats::Add(const ClusterStats& other) {
  count += other.count;
  sum_position += other.sum_position;
  sum_color += other.sum_color;
  sum_abs_normal_z += other.sum_abs_normal_z;
  box.Extend(other.box);
}

SegmentGraph BuildSegmentGraph(const std::string& scene_id, const TriangleMesh& scan,
                               const Segmentation* file_segments,
                               const SegmentGraphOptions& options) {
  options.Check();
  const size_t n = scan.NumVertices();
  CAOA_CHECK_INPUT(n > 0, scene_id, "the scan has no vertices");
  for (const Vector3f& p : scan.vertices) {
    CAOA_CHECK_INPUT(p.allFinite(), scene_id, "the scan has non-finite vertex coordinates");
  }
  CAOA_CHECK_INPUT(scan.vertex_colors.empty() || scan.vertex_colors.size() == n, scene_id,
                   scan.vertex_colors.size() << " colours for " << n << " vertices");
  for (const Vector3i& f : scan.faces) {
    CAOA_CHECK_INPUT(f.minCoeff() >= 0 && static_cast<size_t>(f.maxCoeff()) < n, scene_id,
                     "a face refers to a vertex that does not exist");
  }
  const bool has_file = file_segments != nullptr && !file_segments->seg_indices.empty();
  if (has_file) {
    CAOA_CHECK_INPUT(file_segments->seg_indices.size() == n, scene_id,
                     "the segmentation has " << file_segments->seg_indices.size() << " entries for "
                                             << n << " vertices");
  }
  SegmentSource source = options.source;
  if (source == SegmentSource::kAuto) {
    source = has_file ? SegmentSource::kFile
                      : (scan.faces.empty() ? SegmentSource::kKnn : SegmentSource::kMesh);
  }
  CAOA_CHECK_INPUT(source != SegmentSource::kFile || has_file, scene_id,
                   "--segments file but the scan has no segs file");
  CAOA_CHECK_INPUT(source != SegmentSource::kMesh || !scan.faces.empty(), scene_id,
                   "--segments mesh but the scan has no faces");

  std::vector<int> vertex_segment;
  std::vector<std::pair<int, int>> graph_edges;
  Points normals;
  if (source == SegmentSource::kKnn) {
    vertex_segment = SegmentPointCloud(scan.vertices, options.knn, &graph_edges, &normals);
  } else {
    vertex_segment =
        source == SegmentSource::kFile
            ? file_segments->seg_indices
            : SegmentMesh(scan, {}, options.mesh_k_threshold, options.mesh_min_vertices);
    graph_edges = MeshEdges(scan);
    normals = MeshVertexNormals(scan);
  }

  SegmentGraph graph;
  graph.num_vertices = static_cast<int>(n);
  // Segment ids -> indices, by smallest vertex.
  std::map<int, int> index_of_id;
  std::vector<int> vertex_index(n);
  for (size_t v = 0; v < n; ++v) {
    const auto [it, inserted] =
        index_of_id.emplace(vertex_segment[v], static_cast<int>(graph.segment_vertices.size()));
    if (inserted) graph.segment_vertices.emplace_back();
    graph.segment_vertices[it->second].push_back(static_cast<int>(v));
    vertex_index[v] = it->second;
  }
  std::vector<float> zs(n);
  for (size_t v = 0; v < n; ++v) zs[v] = scan.vertices[v].z();
  const size_t q = n / 100;
  std::nth_element(zs.begin(), zs.begin() + q, zs.end());
  graph.floor_z = zs[q];

  const int num_segments = graph.num_segments();
  graph.stats.resize(num_segments);
  graph.sample_position.resize(num_segments);
  graph.sample_normal.resize(num_segments);
  graph.sample_color.resize(num_segments);
  const Vector3f grey(0.5f, 0.5f, 0.5f);
  for (int s = 0; s < num_segments; ++s) {
    const std::vector<int>& vertices = graph.segment_vertices[s];
    ClusterStats& stats = graph.stats[s];
    auto oriented = [&](int v) {
      Vector3f normal = normals[v];
      if (normal.z() < 0.0f) normal = -normal;
      return normal;
    };
    for (int v : vertices) {
      const Vector3f& color = scan.vertex_colors.empty() ? grey : scan.vertex_colors[v];
      ++stats.count;
      stats.sum_position += scan.vertices[v].cast<double>();
      stats.sum_color += color.cast<double>();
      stats.sum_abs_normal_z += std::abs(normals[v].z());
      stats.box.Extend(scan.vertices[v]);
    }
    // An even stride through the segment's vertices (deterministic).
    const size_t m = std::min<size_t>(vertices.size(), options.samples_per_segment);
    for (size_t k = 0; k < m; ++k) {
      const int v = vertices[(2 * k + 1) * vertices.size() / (2 * m)];
      graph.sample_position[s].push_back(scan.vertices[v]);
      graph.sample_normal[s].push_back(oriented(v));
      graph.sample_color[s].push_back(scan.vertex_colors.empty() ? grey : scan.vertex_colors[v]);
    }
  }
  graph.edges = SegmentAdjacency(vertex_index, graph_edges);
  return graph;
}

}  // namespace caoa
