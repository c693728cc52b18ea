// Private to caoa_sim: the triangle-mesh primitives of the procedural CAD library and the
// per-category generators built from them (see cad_library.h for the public interface).
//
// Every primitive is a closed, consistently wound (outward-facing) triangle mesh; a model is a
// union of such parts that may overlap, as in ShapeNet. Generators work in metres with the floor
// at y = 0, +Y up, the front of the object towards -Z and its back towards +Z; the library then
// normalises the result into the ShapeNet frame.
//
// Symmetry by construction: round outlines are built quadrant by quadrant with exact 90-degree
// rotations of the first quadrant, and mirrored parts use exact negation, so a model that is
// claimed to be 2- or 4-fold symmetric about the Y axis is symmetric to float precision.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "caoa/geometry/types.h"
#include "caoa/io/scan2cad.h"
#include "caoa/util/random.h"

namespace caoa::cad_shapes {

// A rectangle with rounded corners in the XZ plane, centred on the Y axis; a circle when
// half_x == half_z == corner_radius.
struct RoundedRect {
  float half_x = 0.5f;
  float half_z = 0.5f;
  float corner_radius = 0.0f;

  static RoundedRect Circle(float radius) { return {radius, radius, radius}; }
  // The outline offset inwards by `amount` (outwards when negative). The corner radius keeps a
  // small positive floor so that rings never collapse to repeated points.
  RoundedRect Inset(float amount) const;
  // Scales the half sizes and the corner radius.
  RoundedRect Scaled(float factor) const;
};

// Points of the outline at height y, in the order of increasing angle from +X towards +Z:
// `segments_per_corner` points per corner (one point exactly at each corner when the corner
// radius is zero). The quadrants are exact 90-degree rotations of each other.
Points OutlineRing(const RoundedRect& outline, float y, int segments_per_corner,
                   float center_x = 0.0f, float center_z = 0.0f);

// One cross-section of a loft along Y.
struct LoftSection {
  RoundedRect outline;
  float y = 0.0f;
  float center_x = 0.0f;
  float center_z = 0.0f;
};

// A closed surface through the sections, in order. With `cyclic_profile` false the first and
// last sections are closed by flat caps (a solid such as a slab, a vase or an open container
// whose profile runs outer wall -> rim -> inner wall); with true the last section connects back
// to the first (a ring-shaped solid such as a lamp shade).
TriangleMesh Loft(const std::vector<LoftSection>& sections, int segments_per_corner,
                  bool cyclic_profile = false);

// Axis-aligned box.
TriangleMesh Box(const Vector3f& min, const Vector3f& max);
// Box rotated by `rotation` about its centre.
TriangleMesh OrientedBox(const Vector3f& center, const Eigen::Matrix3f& rotation,
                         const Vector3f& half_extent);
// A vertical prism with a rounded outline between heights y0 < y1, the outline's edges
// optionally bevelled by `bevel` (a cushion-like rounded edge).
TriangleMesh Slab(const RoundedRect& outline, float y0, float y1, int segments_per_corner,
                  float bevel = 0.0f, float center_x = 0.0f, float center_z = 0.0f);
// A vertical cylinder (or frustum) with its bottom centre at `bottom_center`.
TriangleMesh Cylinder(const Vector3f& bottom_center, float radius, float height,
                      int segments_per_corner, float top_radius = -1.0f);
// A rounded panel in the XY plane (a backrest, a headboard, a screen) centred at `center`, with
// thickness along Z.
TriangleMesh PanelXY(const Vector3f& center, float half_x, float half_y, float corner_radius,
                     float thickness, int segments_per_corner, float bevel = 0.0f);
// A round tube of `radius` along the polyline `path` (at least two points), capped at both ends,
// or closed on itself when `closed_loop` (a ring).
TriangleMesh Tube(const Points& path, float radius, int segments_per_corner,
                  bool closed_loop = false);
// A straight rod between two points.
TriangleMesh Rod(const Vector3f& from, const Vector3f& to, float radius, int segments_per_corner);
// A torus around the vertical axis through `center` (a rim, a ring, a door seal).
TriangleMesh Torus(const Vector3f& center, float major_radius, float minor_radius,
                   int major_segments_per_quadrant, int minor_segments_per_corner);
TriangleMesh Sphere(const Vector3f& center, float radius, int segments_per_corner);
// The polyline through `corners` with every interior corner replaced by a smooth fillet
// (a quadratic Bezier arc) that starts `radius` before the corner (clamped to half of the
// adjacent segments), sampled with `arc_steps` segments.
Points RoundedPath(const Points& corners, float radius, int arc_steps);

// Rigid transforms of parts (in place): p -> rotation * p + translation.
void TransformPart(const Eigen::Matrix3f& rotation, const Vector3f& translation,
                   TriangleMesh* part);
Eigen::Matrix3f RotationX(float radians);
Eigen::Matrix3f RotationY(float radians);
// Exact copies rotated about the Y axis by 180 degrees ((x, z) -> (-x, -z)) and by 90 degrees
// ((x, z) -> (z, -x)), computed by negation and swapping so that symmetry is exact.
TriangleMesh RotatedY180(const TriangleMesh& part);
TriangleMesh RotatedY90(const TriangleMesh& part);
// The part mirrored at the plane x = 0, its winding reversed so that it stays outward-facing.
TriangleMesh MirroredX(const TriangleMesh& part);

// Volume enclosed by a closed mesh, positive when the faces are wound outwards.
double SignedVolume(const TriangleMesh& mesh);
// Reverses the winding of every face when the enclosed volume is negative.
void OrientOutward(TriangleMesh* mesh);

// What a generator builds: the mesh in metres (not yet normalised), a readable description of
// the construction and the symmetry the construction guarantees.
struct GeneratedShape {
  TriangleMesh mesh;
  std::string variant;
  Symmetry symmetry = Symmetry::kNone;
};

// Builds one random model of `category` ("chair", "table", ...), drawing every parameter from
// `rng`. Throws caoa::Error for a category without a generator.
GeneratedShape GenerateShape(const std::string& category, Rng* rng);

}  // namespace caoa::cad_shapes
