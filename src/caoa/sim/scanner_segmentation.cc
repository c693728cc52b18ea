// ScanNet-style over-segmentation: Felzenszwalb-Huttenlocher graph segmentation on mesh edges.

#include <algorithm>
#include <numeric>
#include <utility>

#include "caoa/sim/scanner.h"
#include "caoa/sim/scanner_internal.h"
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

// Each undirected mesh edge once, in a deterministic order.
std::vector<std::pair<int, int>> UniqueEdges(const TriangleMesh& mesh) {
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

// 1 - cos(angle between the vertex normals). Convex creases (the surface falls away on both
// sides, as across the edges of a box) get the square of that, so that the faces of one object
// part join more easily than surfaces meeting at a concave joint, where one object stands on or
// against another.
std::vector<WeightedEdge> NormalDifferenceEdges(const TriangleMesh& mesh) {
  const Points normals = scanner_internal::VertexNormals(mesh);
  std::vector<WeightedEdge> edges;
  for (const auto& [a, b] : UniqueEdges(mesh)) {
    float weight = std::max(0.0f, 1.0f - normals[a].dot(normals[b]));
    const bool convex = (normals[a] - normals[b]).dot(mesh.vertices[b] - mesh.vertices[a]) < 0.0f;
    if (convex) weight *= weight;
    edges.push_back({a, b, weight});
  }
  std::stable_sort(edges.begin(), edges.end(), [](const WeightedEdge& x, const WeightedEdge& y) {
    return x.weight < y.weight;
  });
  return edges;
}

}  // namespace

std::vector<int> SegmentMesh(const TriangleMesh& mesh, const std::vector<int>& vertex_instance,
                             double k_threshold, int min_vertices) {
  mesh.Check();
  CAOA_CHECK(vertex_instance.empty() || vertex_instance.size() == mesh.NumVertices())
      << vertex_instance.size() << " instances for " << mesh.NumVertices() << " vertices";
  CAOA_CHECK_GE(k_threshold, 0.0);
  CAOA_CHECK_GE(min_vertices, 1);
  const int num_vertices = static_cast<int>(mesh.NumVertices());
  auto same_instance = [&](int a, int b) {
    return vertex_instance.empty() || vertex_instance[a] == vertex_instance[b];
  };
  const std::vector<WeightedEdge> edges = NormalDifferenceEdges(mesh);
  Components components(num_vertices);
  const auto threshold = [&](int root) {
    return components.Internal(root) + static_cast<float>(k_threshold / components.Size(root));
  };
  // Felzenszwalb-Huttenlocher: join two components when the edge between them is no heavier than
  // either's internal difference plus k / size.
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

}  // namespace caoa
