// DecimateForBrowser (viewer_page.h): the one file of the viewer that includes Open3D.
#include <open3d/geometry/TriangleMesh.h>

#include <algorithm>
#include <cmath>

#include "caoa/pipeline/viewer_page.h"
#include "caoa/util/check.h"

namespace caoa {

TriangleMesh DecimateForBrowser(const TriangleMesh& mesh, int max_faces) {
  CAOA_CHECK_GT(max_faces, 0);
  const size_t limit = static_cast<size_t>(max_faces);
  if (mesh.faces.empty()) {
    // A point cloud: every k-th vertex (no faces to keep).
    if (mesh.vertices.size() <= limit) return mesh;
    const size_t stride = (mesh.vertices.size() + limit - 1) / limit;
    const bool colored = mesh.vertex_colors.size() == mesh.vertices.size();
    TriangleMesh out;
    for (size_t v = 0; v < mesh.vertices.size(); v += stride) {
      out.vertices.push_back(mesh.vertices[v]);
      if (colored) out.vertex_colors.push_back(mesh.vertex_colors[v]);
    }
    return out;
  }
  if (mesh.faces.size() <= limit) return mesh;
  open3d::geometry::TriangleMesh input;
  input.vertices_.reserve(mesh.vertices.size());
  for (const Vector3f& v : mesh.vertices) input.vertices_.push_back(v.cast<double>());
  for (const Vector3i& f : mesh.faces) input.triangles_.push_back(f);
  if (mesh.vertex_colors.size() == mesh.vertices.size()) {
    for (const Vector3f& c : mesh.vertex_colors) input.vertex_colors_.push_back(c.cast<double>());
  }
  // The cell of a regular grid with max_faces / 2 vertices on the mesh's area, then larger.
  double area = 0.0;
  for (const Vector3i& f : mesh.faces) {
    area += 0.5 * (mesh.vertices[f[1]] - mesh.vertices[f[0]])
                      .cross(mesh.vertices[f[2]] - mesh.vertices[f[0]])
                      .norm();
  }
  double cell = std::sqrt(std::max(area, 1e-6) / (0.5 * max_faces));
  for (int attempt = 0; attempt < 40; ++attempt, cell *= 1.25) {
    std::shared_ptr<open3d::geometry::TriangleMesh> simplified = input.SimplifyVertexClustering(
        cell, open3d::geometry::MeshBase::SimplificationContraction::Average);
    simplified->RemoveDegenerateTriangles();
    simplified->RemoveDuplicatedTriangles();
    simplified->RemoveUnreferencedVertices();
    if (simplified->triangles_.size() > limit) continue;
    TriangleMesh out;
    for (const Eigen::Vector3d& v : simplified->vertices_) out.vertices.push_back(v.cast<float>());
    for (const Eigen::Vector3i& f : simplified->triangles_) out.faces.push_back(f);
    if (simplified->vertex_colors_.size() == simplified->vertices_.size()) {
      for (const Eigen::Vector3d& c : simplified->vertex_colors_) {
        out.vertex_colors.push_back(c.cast<float>());
      }
    }
    return out;
  }
  throw Error("could not decimate a mesh of " + std::to_string(mesh.faces.size()) + " faces to " +
              std::to_string(max_faces));
}

}  // namespace caoa
