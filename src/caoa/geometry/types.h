// The light geometry types used everywhere in caoa. Points are float (as in the file formats and
// in the networks' tensors); pose arithmetic is double (see pose.h). Open3D and PCL types appear
// only inside .cc files that need those libraries.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <vector>

namespace caoa {

using Vector3f = Eigen::Vector3f;
using Vector3d = Eigen::Vector3d;
using Vector3i = Eigen::Vector3i;
using Points = std::vector<Vector3f>;

// An axis-aligned box. A default-constructed box is empty (min > max).
struct Aabb {
  Vector3f min = Vector3f::Constant(std::numeric_limits<float>::infinity());
  Vector3f max = Vector3f::Constant(-std::numeric_limits<float>::infinity());

  static Aabb FromPoints(const Points& points);
  static Aabb FromCenterHalfExtent(const Vector3f& center, const Vector3f& half_extent);
  bool IsEmpty() const { return !(min.array() <= max.array()).all(); }
  void Extend(const Vector3f& point);
  void Extend(const Aabb& other);
  Vector3f Center() const { return 0.5f * (min + max); }
  Vector3f Extent() const { return max - min; }  // Full side lengths.
  float Volume() const;
  bool Contains(const Vector3f& point) const;
  // Grows every side length by `amount` (the box keeps its centre): Dim_ctxt = Dim_obj + R_ctxt.
  Aabb GrownBy(float amount) const;
  float IntersectionVolume(const Aabb& other) const;
  float IoU(const Aabb& other) const;
};

// A point cloud with optional per-point normals and colours (RGB in [0, 1]).
struct PointCloud {
  Points points;
  Points normals;  // Empty or points.size().
  Points colors;   // Empty or points.size().

  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool HasNormals() const { return !normals.empty(); }
  bool HasColors() const { return !colors.empty(); }
  // Throws caoa::Error when attribute sizes disagree or a coordinate is not finite.
  void Check() const;
  // Keeps the points whose indices are given, with their attributes.
  PointCloud Select(const std::vector<int>& indices) const;
};

// An indexed triangle mesh with optional per-vertex colours (RGB in [0, 1]).
struct TriangleMesh {
  Points vertices;
  std::vector<Vector3i> faces;
  Points vertex_colors;  // Empty or vertices.size().

  size_t NumVertices() const { return vertices.size(); }
  size_t NumFaces() const { return faces.size(); }
  bool empty() const { return faces.empty(); }
  // Throws caoa::Error on out-of-range face indices, bad attribute sizes or non-finite vertices.
  void Check() const;
  // Appends `other`, offsetting its face indices.
  void Append(const TriangleMesh& other);
  double SurfaceArea() const;
};

// Applies a 4x4 affine transform to points / meshes (in place).
void TransformPoints(const Eigen::Matrix4d& transform, Points* points);
void TransformMesh(const Eigen::Matrix4d& transform, TriangleMesh* mesh);
Points TransformedPoints(const Eigen::Matrix4d& transform, const Points& points);

// Mean of the points (zero for an empty set).
Vector3f Centroid(const Points& points);

}  // namespace caoa
