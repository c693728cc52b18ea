#include "caoa/geometry/types.h"

#include <algorithm>
#include <cmath>

#include "caoa/util/check.h"

namespace caoa {

Aabb Aabb::FromPoints(const Points& points) {
  Aabb box;
  for (const Vector3f& p : points) box.Extend(p);
  return box;
}

Aabb Aabb::FromCenterHalfExtent(const Vector3f& center, const Vector3f& half_extent) {
  Aabb box;
  box.min = center - half_extent;
  box.max = center + half_extent;
  return box;
}

void Aabb::Extend(const Vector3f& point) {
  min = min.cwiseMin(point);
  max = max.cwiseMax(point);
}

void Aabb::Extend(const Aabb& other) {
  if (other.IsEmpty()) return;
  min = min.cwiseMin(other.min);
  max = max.cwiseMax(other.max);
}

float Aabb::Volume() const { return IsEmpty() ? 0.0f : Extent().prod(); }

bool Aabb::Contains(const Vector3f& point) const {
  return (point.array() >= min.array()).all() && (point.array() <= max.array()).all();
}

Aabb Aabb::GrownBy(float amount) const {
  Aabb box = *this;
  box.min.array() -= 0.5f * amount;
  box.max.array() += 0.5f * amount;
  return box;
}

float Aabb::IntersectionVolume(const Aabb& other) const {
  if (IsEmpty() || other.IsEmpty()) return 0.0f;
  const Vector3f low = min.cwiseMax(other.min);
  const Vector3f high = max.cwiseMin(other.max);
  const Vector3f side = (high - low).cwiseMax(Vector3f::Zero());
  return side.prod();
}

float Aabb::IoU(const Aabb& other) const {
  const float inter = IntersectionVolume(other);
  const float uni = Volume() + other.Volume() - inter;
  return uni > 0.0f ? inter / uni : 0.0f;
}

void PointCloud::Check() const {
  CAOA_CHECK(normals.empty() || normals.size() == points.size()) << "normals size mismatch";
  CAOA_CHECK(colors.empty() || colors.size() == points.size()) << "colors size mismatch";
  for (const Vector3f& p : points) CAOA_CHECK(p.allFinite()) << "non-finite point";
}

PointCloud PointCloud::Select(const std::vector<int>& indices) const {
  PointCloud out;
  out.points.reserve(indices.size());
  for (int i : indices) {
    CAOA_CHECK(i >= 0 && static_cast<size_t>(i) < points.size()) << "index " << i;
    out.points.push_back(points[i]);
    if (HasNormals()) out.normals.push_back(normals[i]);
    if (HasColors()) out.colors.push_back(colors[i]);
  }
  return out;
}

void TriangleMesh::Check() const {
  CAOA_CHECK(vertex_colors.empty() || vertex_colors.size() == vertices.size())
      << "vertex colour count " << vertex_colors.size() << " vs " << vertices.size();
  const int n = static_cast<int>(vertices.size());
  for (const Vector3i& f : faces) {
    CAOA_CHECK((f.array() >= 0).all() && (f.array() < n).all())
        << "face index out of range [0, " << n << ")";
  }
  for (const Vector3f& v : vertices) CAOA_CHECK(v.allFinite()) << "non-finite vertex";
}

void TriangleMesh::Append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  const bool colored = (vertices.empty() || !vertex_colors.empty()) && !other.vertex_colors.empty();
  if (!colored) vertex_colors.clear();
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  if (colored) {
    vertex_colors.insert(vertex_colors.end(), other.vertex_colors.begin(),
                         other.vertex_colors.end());
  }
  faces.reserve(faces.size() + other.faces.size());
  for (const Vector3i& f : other.faces) faces.push_back(f.array() + offset);
}

double TriangleMesh::SurfaceArea() const {
  double area = 0.0;
  for (const Vector3i& f : faces) {
    const Vector3d a = vertices[f[0]].cast<double>();
    const Vector3d b = vertices[f[1]].cast<double>();
    const Vector3d c = vertices[f[2]].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

void TransformPoints(const Eigen::Matrix4d& transform, Points* points) {
  const Eigen::Matrix3d linear = transform.topLeftCorner<3, 3>();
  const Eigen::Vector3d translation = transform.topRightCorner<3, 1>();
  for (Vector3f& p : *points) p = (linear * p.cast<double>() + translation).cast<float>();
}

void TransformMesh(const Eigen::Matrix4d& transform, TriangleMesh* mesh) {
  TransformPoints(transform, &mesh->vertices);
  // A reflection flips the winding; keep outward normals consistent.
  if (transform.topLeftCorner<3, 3>().determinant() < 0) {
    for (Vector3i& f : mesh->faces) std::swap(f[1], f[2]);
  }
}

Points TransformedPoints(const Eigen::Matrix4d& transform, const Points& points) {
  Points out = points;
  TransformPoints(transform, &out);
  return out;
}

Vector3f Centroid(const Points& points) {
  if (points.empty()) return Vector3f::Zero();
  Vector3d sum = Vector3d::Zero();
  for (const Vector3f& p : points) sum += p.cast<double>();
  return (sum / static_cast<double>(points.size())).cast<float>();
}

}  // namespace caoa
