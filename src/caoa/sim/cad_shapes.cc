// The primitives of cad_shapes.h and the dispatch to the per-family generators
// (cad_shapes_<family>.cc).
#include "caoa/sim/cad_shapes.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "caoa/sim/cad_shapes_internal.h"
#include "caoa/util/check.h"

namespace caoa::cad_shapes {
namespace {

constexpr float kMinCornerRadius = 0.001f;  // 1 mm: keeps inset rings from collapsing.

// (x, z) rotated by +90 degrees in the XZ plane (from +X towards +Z), `quarters` times. Exact.
Eigen::Vector2f RotateQuarters(Eigen::Vector2f d, int quarters) {
  for (int i = 0; i < quarters; ++i) d = Eigen::Vector2f(-d.y(), d.x());
  return d;
}

// Joins consecutive rings (all of the same size) into a closed surface: flat fans close the
// first and last ring unless the rings form a cycle. The result is oriented outwards.
TriangleMesh StitchRings(const std::vector<Points>& rings, bool cyclic) {
  CAOA_CHECK(rings.size() >= 2) << "a loft needs at least two rings";
  const int m = static_cast<int>(rings.front().size());
  CAOA_CHECK(m >= 3) << "rings need at least three points";
  TriangleMesh mesh;
  for (const Points& ring : rings) {
    CAOA_CHECK_EQ(static_cast<int>(ring.size()), m);
    mesh.vertices.insert(mesh.vertices.end(), ring.begin(), ring.end());
  }
  const int num_rings = static_cast<int>(rings.size());
  const int num_bands = cyclic ? num_rings : num_rings - 1;
  for (int i = 0; i < num_bands; ++i) {
    const int a0 = i * m;
    const int b0 = ((i + 1) % num_rings) * m;
    for (int j = 0; j < m; ++j) {
      const int j1 = (j + 1) % m;
      mesh.faces.emplace_back(a0 + j, a0 + j1, b0 + j1);
      mesh.faces.emplace_back(a0 + j, b0 + j1, b0 + j);
    }
  }
  if (!cyclic) {
    const int first_center = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(Centroid(rings.front()));
    const int last_center = first_center + 1;
    mesh.vertices.push_back(Centroid(rings.back()));
    const int last0 = (num_rings - 1) * m;
    for (int j = 0; j < m; ++j) {
      const int j1 = (j + 1) % m;
      mesh.faces.emplace_back(first_center, j1, j);
      mesh.faces.emplace_back(last_center, last0 + j, last0 + j1);
    }
  }
  OrientOutward(&mesh);
  return mesh;
}

// A unit vector perpendicular to `direction`.
Vector3f AnyPerpendicular(const Vector3f& direction) {
  const Vector3f abs = direction.cwiseAbs();
  Vector3f axis = Vector3f::UnitX();
  if (abs.y() <= abs.x() && abs.y() <= abs.z()) axis = Vector3f::UnitY();
  if (abs.z() < abs.x() && abs.z() < abs.y()) axis = Vector3f::UnitZ();
  return (axis - axis.dot(direction) * direction).normalized();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Primitives.

RoundedRect RoundedRect::Inset(float amount) const {
  RoundedRect result;
  result.half_x = half_x - amount;
  result.half_z = half_z - amount;
  CAOA_CHECK(result.half_x > 0.0f && result.half_z > 0.0f)
      << "outline inset " << amount << " exceeds its half size " << half_x << " x " << half_z;
  result.corner_radius = corner_radius > 0.0f ? std::max(corner_radius - amount,
                                                         std::min(kMinCornerRadius, corner_radius))
                                              : 0.0f;
  result.corner_radius = std::min(result.corner_radius, std::min(result.half_x, result.half_z));
  return result;
}

RoundedRect RoundedRect::Scaled(float factor) const {
  return {half_x * factor, half_z * factor, corner_radius * factor};
}

Points OutlineRing(const RoundedRect& outline, float y, int segments_per_corner, float center_x,
                   float center_z) {
  CAOA_CHECK(outline.half_x > 0.0f && outline.half_z > 0.0f) << "empty outline";
  const float radius =
      std::clamp(outline.corner_radius, 0.0f, std::min(outline.half_x, outline.half_z));
  const int per_corner = radius > 0.0f ? std::max(1, segments_per_corner) : 1;
  const Eigen::Vector2f corner_centers[4] = {
      {outline.half_x - radius, outline.half_z - radius},
      {-(outline.half_x - radius), outline.half_z - radius},
      {-(outline.half_x - radius), -(outline.half_z - radius)},
      {outline.half_x - radius, -(outline.half_z - radius)}};
  Points ring;
  ring.reserve(4 * per_corner);
  for (int quadrant = 0; quadrant < 4; ++quadrant) {
    for (int j = 0; j < per_corner; ++j) {
      const float angle = (j + 0.5f) * (0.5f * kPi) / per_corner;
      const Eigen::Vector2f offset =
          RotateQuarters(Eigen::Vector2f(std::cos(angle), std::sin(angle)), quadrant);
      const Eigen::Vector2f p = corner_centers[quadrant] + radius * offset;
      ring.emplace_back(center_x + p.x(), y, center_z + p.y());
    }
  }
  return ring;
}

TriangleMesh Loft(const std::vector<LoftSection>& sections, int segments_per_corner,
                  bool cyclic_profile) {
  // Rings must have equal sizes: a sharp section forces one point per corner everywhere.
  int per_corner = segments_per_corner;
  for (const LoftSection& section : sections) {
    if (section.outline.corner_radius <= 0.0f) per_corner = 1;
  }
  std::vector<Points> rings;
  rings.reserve(sections.size());
  for (const LoftSection& section : sections) {
    rings.push_back(
        OutlineRing(section.outline, section.y, per_corner, section.center_x, section.center_z));
  }
  return StitchRings(rings, cyclic_profile);
}

TriangleMesh Box(const Vector3f& min, const Vector3f& max) {
  CAOA_CHECK((min.array() < max.array()).all()) << "degenerate box";
  TriangleMesh mesh;
  mesh.vertices = {{min.x(), min.y(), min.z()}, {max.x(), min.y(), min.z()},
                   {max.x(), max.y(), min.z()}, {min.x(), max.y(), min.z()},
                   {min.x(), min.y(), max.z()}, {max.x(), min.y(), max.z()},
                   {max.x(), max.y(), max.z()}, {min.x(), max.y(), max.z()}};
  mesh.faces = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                {3, 7, 6}, {3, 6, 2}, {0, 4, 7}, {0, 7, 3}, {1, 2, 6}, {1, 6, 5}};
  return mesh;
}

TriangleMesh OrientedBox(const Vector3f& center, const Eigen::Matrix3f& rotation,
                         const Vector3f& half_extent) {
  TriangleMesh box = Box(-half_extent, half_extent);
  TransformPart(rotation, center, &box);
  return box;
}

TriangleMesh Slab(const RoundedRect& outline, float y0, float y1, int segments_per_corner,
                  float bevel, float center_x, float center_z) {
  CAOA_CHECK_LT(y0, y1);
  const auto section = [&](const RoundedRect& o, float y) {
    return LoftSection{o, y, center_x, center_z};
  };
  bevel = std::min({bevel, 0.45f * (y1 - y0), 0.45f * outline.half_x, 0.45f * outline.half_z});
  if (bevel <= 0.0f) return Loft({section(outline, y0), section(outline, y1)}, segments_per_corner);
  const RoundedRect inner = outline.Inset(bevel);
  return Loft({section(inner, y0), section(outline, y0 + bevel), section(outline, y1 - bevel),
               section(inner, y1)},
              segments_per_corner);
}

TriangleMesh Cylinder(const Vector3f& bottom_center, float radius, float height,
                      int segments_per_corner, float top_radius) {
  if (top_radius < 0.0f) top_radius = radius;
  const float y0 = bottom_center.y();
  return Loft(
      {{RoundedRect::Circle(radius), y0, bottom_center.x(), bottom_center.z()},
       {RoundedRect::Circle(top_radius), y0 + height, bottom_center.x(), bottom_center.z()}},
      segments_per_corner);
}

TriangleMesh PanelXY(const Vector3f& center, float half_x, float half_y, float corner_radius,
                     float thickness, int segments_per_corner, float bevel) {
  TriangleMesh panel = Slab({half_x, half_y, corner_radius}, -0.5f * thickness, 0.5f * thickness,
                            segments_per_corner, bevel);
  // (x, y, z) -> (x, z, -y): the outline moves into the XY plane, the thickness onto Z. Written
  // with exact entries so that symmetric panels stay exactly symmetric.
  Eigen::Matrix3f swap_yz;
  swap_yz << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  TransformPart(swap_yz, center, &panel);
  return panel;
}

TriangleMesh Tube(const Points& path, float radius, int segments_per_corner, bool closed_loop) {
  const int n = static_cast<int>(path.size());
  CAOA_CHECK_GE(n, 2);
  const Points circle = OutlineRing(RoundedRect::Circle(radius), 0.0f, segments_per_corner);
  std::vector<Vector3f> tangents(n);
  for (int i = 0; i < n; ++i) {
    const bool has_prev = closed_loop || i > 0;
    const bool has_next = closed_loop || i + 1 < n;
    Vector3f tangent = Vector3f::Zero();
    if (has_prev) tangent += (path[i] - path[(i - 1 + n) % n]).normalized();
    if (has_next) tangent += (path[(i + 1) % n] - path[i]).normalized();
    CAOA_CHECK(tangent.squaredNorm() > 1e-12f) << "tube path folds back on itself";
    tangents[i] = tangent.normalized();
  }
  // Parallel transport of the cross-section frame along the path (no twist).
  std::vector<Points> rings;
  Vector3f u = AnyPerpendicular(tangents[0]);
  for (int i = 0; i < n; ++i) {
    u = (u - u.dot(tangents[i]) * tangents[i]).normalized();
    const Vector3f v = tangents[i].cross(u);
    Points ring;
    ring.reserve(circle.size());
    for (const Vector3f& c : circle) ring.push_back(path[i] + c.x() * u + c.z() * v);
    rings.push_back(std::move(ring));
  }
  return StitchRings(rings, closed_loop);
}

TriangleMesh Rod(const Vector3f& from, const Vector3f& to, float radius, int segments_per_corner) {
  return Tube({from, to}, radius, segments_per_corner);
}

TriangleMesh Torus(const Vector3f& center, float major_radius, float minor_radius,
                   int major_segments_per_quadrant, int minor_segments_per_corner) {
  CAOA_CHECK(minor_radius < major_radius) << "self-intersecting torus";
  const Points spine =
      OutlineRing(RoundedRect::Circle(major_radius), 0.0f, major_segments_per_quadrant);
  const Points section =
      OutlineRing(RoundedRect::Circle(minor_radius), 0.0f, minor_segments_per_corner);
  std::vector<Points> rings;
  for (const Vector3f& s : spine) {
    const Vector3f radial = s / major_radius;
    Points ring;
    for (const Vector3f& c : section) {
      ring.push_back(center + s + c.x() * radial + c.z() * Vector3f::UnitY());
    }
    rings.push_back(std::move(ring));
  }
  return StitchRings(rings, /*cyclic=*/true);
}

TriangleMesh Sphere(const Vector3f& center, float radius, int segments_per_corner) {
  const int latitudes = 2 * std::max(1, segments_per_corner) + 1;
  std::vector<LoftSection> sections;
  for (int i = 0; i < latitudes; ++i) {
    const float polar = kPi * (i + 0.5f) / latitudes;
    sections.push_back({RoundedRect::Circle(radius * std::sin(polar)),
                        center.y() - radius * std::cos(polar), center.x(), center.z()});
  }
  return Loft(sections, segments_per_corner);
}

Points RoundedPath(const Points& corners, float radius, int arc_steps) {
  CAOA_CHECK_GE(corners.size(), 2u);
  Points path = {corners.front()};
  for (size_t i = 1; i + 1 < corners.size(); ++i) {
    const Vector3f& a = corners[i - 1];
    const Vector3f& b = corners[i];
    const Vector3f& c = corners[i + 1];
    const float cut = std::min({radius, 0.5f * (b - a).norm(), 0.5f * (c - b).norm()});
    const Vector3f start = b + cut * (a - b).normalized();
    const Vector3f end = b + cut * (c - b).normalized();
    for (int s = 0; s <= arc_steps; ++s) {
      const float t = static_cast<float>(s) / arc_steps;
      path.push_back((1 - t) * (1 - t) * start + 2 * (1 - t) * t * b + t * t * end);
    }
  }
  path.push_back(corners.back());
  return path;
}

void TransformPart(const Eigen::Matrix3f& rotation, const Vector3f& translation,
                   TriangleMesh* part) {
  for (Vector3f& v : part->vertices) v = rotation * v + translation;
}

Eigen::Matrix3f RotationX(float radians) {
  return Eigen::AngleAxisf(radians, Vector3f::UnitX()).toRotationMatrix();
}
Eigen::Matrix3f RotationY(float radians) {
  return Eigen::AngleAxisf(radians, Vector3f::UnitY()).toRotationMatrix();
}

TriangleMesh RotatedY180(const TriangleMesh& part) {
  TriangleMesh copy = part;
  for (Vector3f& v : copy.vertices) v = Vector3f(-v.x(), v.y(), -v.z());
  return copy;
}

TriangleMesh RotatedY90(const TriangleMesh& part) {
  TriangleMesh copy = part;
  for (Vector3f& v : copy.vertices) v = Vector3f(v.z(), v.y(), -v.x());
  return copy;
}

TriangleMesh MirroredX(const TriangleMesh& part) {
  TriangleMesh copy = part;
  for (Vector3f& v : copy.vertices) v.x() = -v.x();
  for (Vector3i& f : copy.faces) std::swap(f[1], f[2]);
  return copy;
}

double SignedVolume(const TriangleMesh& mesh) {
  double six_volume = 0.0;
  for (const Vector3i& f : mesh.faces) {
    const Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Vector3d b = mesh.vertices[f[1]].cast<double>();
    const Vector3d c = mesh.vertices[f[2]].cast<double>();
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

void OrientOutward(TriangleMesh* mesh) {
  if (SignedVolume(*mesh) >= 0.0) return;
  for (Vector3i& f : mesh->faces) std::swap(f[1], f[2]);
}

// ----------------------------------------------------------------------------------------------
// Dispatch.

namespace {

using Generator = std::function<GeneratedShape(Rng*)>;

const std::map<std::string, Generator>& Generators() {
  static const std::map<std::string, Generator> generators = {
      {"bathtub", GenerateBathtub}, {"bookshelf", GenerateBookshelf},
      {"cabinet", GenerateCabinet}, {"chair", GenerateChair},
      {"display", GenerateDisplay}, {"sofa", GenerateSofa},
      {"table", GenerateTable},     {"trashbin", GenerateTrashBin},
      {"bed", GenerateBed},         {"file_cabinet", GenerateFileCabinet},
      {"lamp", GenerateLamp},       {"box", GenerateBox},
      {"bag", GenerateBag},         {"printer", GeneratePrinter},
      {"washer", GenerateWasher},
  };
  return generators;
}

}  // namespace

GeneratedShape GenerateShape(const std::string& category, Rng* rng) {
  const auto it = Generators().find(category);
  CAOA_CHECK(it != Generators().end()) << "no CAD generator for category '" << category << "'";
  GeneratedShape shape = it->second(rng);
  shape.mesh.Check();
  return shape;
}

}  // namespace caoa::cad_shapes
