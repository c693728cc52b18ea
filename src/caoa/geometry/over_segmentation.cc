// Felzenszwalb-Huttenlocher graph segmentation on mesh edges or on a k-nearest-neighbour graph.

#include "caoa/geometry/over_segmentation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>

#include "caoa/geometry/knn.h"
#include "caoa/geometry/normals.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

struct WeightedEdge {
  int a = 0;
  int b = 0;
  float weight = 0.0f;
};

// Union-find with union by size and path halving, keeping per component its size and its
// internal difference (the largest edge weight of its minimum spanning tree).
class Components {
 public:
  explicit Components(int count) : parent_(count), size_(count, 1), internal_(count, 0.0f) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int Find(int v) {
    while (parent_[v] != v) {
      parent_[v] = parent_[parent_[v]];
      v = parent_[v];
    }
    return v;
  }
  int Size(int root) const { return size_[root]; }
  float Internal(int root) const { return internal_[root]; }
  // Joins two roots through an edge of weight `weight` (edges arrive in increasing weight, so
  // it is the new component's largest spanning-tree edge).
  void Join(int a, int b, float weight) {
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    internal_[a] = weight;
  }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
  std::vector<float> internal_;
};

// 1 - cos(angle between the normals). Convex creases (the surface falls away on both sides, as
// across the edges of a box) get the square of that, so that the faces of one object part join
// more easily than surfaces meeting at a concave joint, where one object stands on or against
// another. With `unoriented`, the second normal is first turned towards the first.
std::vector<WeightedEdge> NormalDifferenceEdges(const Points& vertices, const Points& normals,
                                                const std::vector<std::pair<int, int>>& pairs,
                                                bool unoriented) {
  std::vector<WeightedEdge> edges;
  edges.reserve(pairs.size());
  for (const auto& [a, b] : pairs) {
    Vector3f nb = normals[b];
    if (unoriented && normals[a].dot(nb) < 0.0f) nb = -nb;
    float weight = std::max(0.0f, 1.0f - normals[a].dot(nb));
    const bool convex = (normals[a] - nb).dot(vertices[b] - vertices[a]) < 0.0f;
    if (convex) weight *= weight;
    edges.push_back({a, b, weight});
  }
  std::stable_sort(edges.begin(), edges.end(), [](const WeightedEdge& x, const WeightedEdge& y) {
    return x.weight < y.weight;
  });
  return edges;
}

std::vector<int> Felzenszwalb(int num_vertices, const std::vector<WeightedEdge>& edges,
                              const std::vector<int>& vertex_instance, double k_threshold,
                              int min_vertices) {
  auto same_instance = [&](int a, int b) {
    return vertex_instance.empty() || vertex_instance[a] == vertex_instance[b];
  };
  Components components(num_vertices);
  const auto threshold = [&](int root) {
    return components.Internal(root) + static_cast<float>(k_threshold / components.Size(root));
  };
  // Join two components when the edge between them is no heavier than either's internal
  // difference plus k / size.
  for (const WeightedEdge& edge : edges) {
    const int a = components.Find(edge.a);
    const int b = components.Find(edge.b);
    if (a == b || !same_instance(edge.a, edge.b)) continue;
    if (edge.weight <= std::min(threshold(a), threshold(b))) components.Join(a, b, edge.weight);
  }
  // Then segments below the minimum size join their lightest-edge neighbour of the same instance.
  for (const WeightedEdge& edge : edges) {
    const int a = components.Find(edge.a);
    const int b = components.Find(edge.b);
    if (a == b || !same_instance(edge.a, edge.b)) continue;
    if (components.Size(a) < min_vertices || components.Size(b) < min_vertices) {
      components.Join(a, b,
                      std::max({edge.weight, components.Internal(a), components.Internal(b)}));
    }
  }
  std::vector<int> segment(num_vertices);
  for (int v = 0; v < num_vertices; ++v) segment[v] = components.Find(v);
  return segment;
}

}  // namespace

void PointSegmentationOptions::Check() const {
  CAOA_CHECK_GE(neighbors, 1);
  CAOA_CHECK_GT(max_edge_m, 0.0);
  CAOA_CHECK_GE(normal_neighbors, 3);
  CAOA_CHECK_GE(k_threshold, 0.0);
  CAOA_CHECK_GE(min_vertices, 1);
}

Points MeshVertexNormals(const TriangleMesh& mesh) {
  Points normals(mesh.NumVertices(), Vector3f::Zero());
  for (const Vector3i& f : mesh.faces) {
    // The cross product's length is twice the area: an area-weighted sum.
    const Vector3f n = (mesh.vertices[f[1]] - mesh.vertices[f[0]])
                           .cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
    for (int k = 0; k < 3; ++k) normals[f[k]] += n;
  }
  for (Vector3f& n : normals) {
    const float norm = n.norm();
    n = norm > 0.0f ? Vector3f(n / norm) : Vector3f::Zero();
  }
  return normals;
}

std::vector<std::pair<int, int>> MeshEdges(const TriangleMesh& mesh) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(3 * mesh.NumFaces());
  for (const Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const int a = f[k];
      const int b = f[(k + 1) % 3];
      if (a != b) edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

std::vector<std::pair<int, int>> KnnEdges(const Points& points, int neighbors, double max_edge_m) {
  CAOA_CHECK_GE(neighbors, 1);
  const KdTree tree(points);
  const float max_squared = static_cast<float>(max_edge_m * max_edge_m);
  std::vector<std::vector<std::pair<int, int>>> per_point(points.size());
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < static_cast<int64_t>(points.size()); ++i) {
    std::vector<float> squared;
    const std::vector<int> nearest = tree.KNearest(points[i], neighbors + 1, &squared);
    for (size_t k = 0; k < nearest.size(); ++k) {
      const int j = nearest[k];
      if (j == i || squared[k] > max_squared) continue;
      per_point[i].emplace_back(std::min<int>(i, j), std::max<int>(i, j));
    }
  }
  std::vector<std::pair<int, int>> edges;
  for (const auto& list : per_point) edges.insert(edges.end(), list.begin(), list.end());
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

std::vector<int> SegmentMesh(const TriangleMesh& mesh, const std::vector<int>& vertex_instance,
                             double k_threshold, int min_vertices) {
  mesh.Check();
  CAOA_CHECK(vertex_instance.empty() || vertex_instance.size() == mesh.NumVertices())
      << vertex_instance.size() << " instances for " << mesh.NumVertices() << " vertices";
  CAOA_CHECK_GE(k_threshold, 0.0);
  CAOA_CHECK_GE(min_vertices, 1);
  const std::vector<WeightedEdge> edges =
      NormalDifferenceEdges(mesh.vertices, MeshVertexNormals(mesh), MeshEdges(mesh), false);
  return Felzenszwalb(static_cast<int>(mesh.NumVertices()), edges, vertex_instance, k_threshold,
                      min_vertices);
}

std::vector<int> SegmentPointCloud(const Points& points, const PointSegmentationOptions& options,
                                   std::vector<std::pair<int, int>>* edges_out,
                                   Points* normals_out) {
  options.Check();
  for (const Vector3f& p : points) CAOA_CHECK(p.allFinite()) << "non-finite point";
  if (points.empty()) return {};
  Points normals = EstimateNormals(points, options.normal_neighbors);
  std::vector<std::pair<int, int>> pairs = KnnEdges(points, options.neighbors, options.max_edge_m);
  const std::vector<WeightedEdge> edges = NormalDifferenceEdges(points, normals, pairs, true);
  if (edges_out != nullptr) *edges_out = std::move(pairs);
  if (normals_out != nullptr) *normals_out = std::move(normals);
  return Felzenszwalb(static_cast<int>(points.size()), edges, {}, options.k_threshold,
                      options.min_vertices);
}

std::vector<SegmentEdge> SegmentAdjacency(const std::vector<int>& vertex_segment,
                                          const std::vector<std::pair<int, int>>& edges) {
  std::map<std::pair<int, int>, int> counts;
  for (const auto& [u, v] : edges) {
    CAOA_CHECK(u >= 0 && v >= 0 && static_cast<size_t>(std::max(u, v)) < vertex_segment.size());
    const int a = vertex_segment[u];
    const int b = vertex_segment[v];
    if (a == b) continue;
    ++counts[{std::min(a, b), std::max(a, b)}];
  }
  std::vector<SegmentEdge> result;
  result.reserve(counts.size());
  for (const auto& [key, count] : counts) result.push_back({key.first, key.second, count});
  return result;
}

}  // namespace caoa
