#include "caoa/sim/cad_shapes.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <map>

#include "caoa/util/check.h"

namespace caoa::cad_shapes {
namespace {

constexpr float kPi = 3.14159265358979f;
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
// Generator helpers.
namespace {

// Segments per corner (a quarter turn) of the round parts, by size and role.
constexpr int kRodSides = 2;      // Thin rods and legs: octagons.
constexpr int kCornerSides = 3;   // Rounded corners of slabs and panels.
constexpr int kRoundSides = 6;    // Medium round parts: 24-gons.
constexpr int kSmoothSides = 12;  // Large round parts of rotation-symmetric models: 48-gons.

float Uniform(Rng* rng, double low, double high) {
  return static_cast<float>(rng->Uniform(low, high));
}

// Index drawn with probability proportional to its weight.
int ChooseWeighted(Rng* rng, const std::vector<double>& weights) {
  double total = 0.0;
  for (double w : weights) total += w;
  double r = rng->Uniform() * total;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (r < weights[i]) return static_cast<int>(i);
    r -= weights[i];
  }
  return static_cast<int>(weights.size()) - 1;
}
int ChooseIndex(Rng* rng, std::initializer_list<double> weights) {
  return ChooseWeighted(rng, std::vector<double>(weights));
}

RoundedRect Lerp(const RoundedRect& a, const RoundedRect& b, float t) {
  return {a.half_x + t * (b.half_x - a.half_x), a.half_z + t * (b.half_z - a.half_z),
          a.corner_radius + t * (b.corner_radius - a.corner_radius)};
}

TriangleMesh BoxFromTo(float x0, float x1, float y0, float y1, float z0, float z1) {
  return Box({std::min(x0, x1), std::min(y0, y1), std::min(z0, z1)},
             {std::max(x0, x1), std::max(y0, y1), std::max(z0, z1)});
}

// Accumulates the parts of a model, its variant tags and its symmetry.
class ModelBuilder {
 public:
  explicit ModelBuilder(const std::string& category) { tags_.push_back(category); }

  void Add(const TriangleMesh& part) { mesh_.Append(part); }
  // The part and its copy rotated by 180 degrees about Y.
  void AddWithHalfTurn(const TriangleMesh& part) {
    Add(part);
    Add(RotatedY180(part));
  }
  // The part and its copies rotated by 90, 180 and 270 degrees about Y.
  void AddWithQuarterTurns(const TriangleMesh& part) {
    TriangleMesh copy = part;
    for (int i = 0; i < 4; ++i) {
      Add(copy);
      copy = RotatedY90(copy);
    }
  }
  // The part and its mirror image at x = 0.
  void AddMirrored(const TriangleMesh& part) {
    Add(part);
    Add(MirroredX(part));
  }
  void Tag(const std::string& tag) { tags_.push_back(tag); }
  void SetSymmetry(Symmetry symmetry) { symmetry_ = symmetry; }

  GeneratedShape Finish() {
    GeneratedShape shape;
    shape.mesh = std::move(mesh_);
    shape.symmetry = symmetry_;
    for (size_t i = 0; i < tags_.size(); ++i) shape.variant += (i ? "/" : "") + tags_[i];
    return shape;
  }

 private:
  TriangleMesh mesh_;
  std::vector<std::string> tags_;
  Symmetry symmetry_ = Symmetry::kNone;
};

// A leg from the floor to `top_y`, its foot moved outwards (away from the Y axis) by `splay`.
struct LegStyle {
  bool round = false;
  float thickness = 0.04f;
  float taper = 1.0f;  // Foot size relative to the top.
  float splay = 0.0f;
};

LegStyle RandomLegStyle(Rng* rng, float min_thickness, float max_thickness, float max_splay) {
  LegStyle style;
  style.round = rng->Bernoulli(0.45);
  style.thickness = Uniform(rng, min_thickness, max_thickness);
  style.taper = rng->Bernoulli(0.5) ? Uniform(rng, 0.55, 0.95) : 1.0f;
  style.splay = rng->Bernoulli(0.3) ? Uniform(rng, 0.0, max_splay) : 0.0f;
  return style;
}

TriangleMesh Leg(float x, float z, float top_y, const LegStyle& style) {
  const float half = 0.5f * style.thickness;
  const RoundedRect top = style.round ? RoundedRect::Circle(half) : RoundedRect{half, half, 0.0f};
  const float foot_x = x + (x > 0 ? style.splay : x < 0 ? -style.splay : 0.0f);
  const float foot_z = z + (z > 0 ? style.splay : z < 0 ? -style.splay : 0.0f);
  return Loft({{top.Scaled(style.taper), 0.0f, foot_x, foot_z}, {top, top_y, x, z}}, kRodSides);
}

// Door and drawer fronts: slabs standing out of a carcass face towards -Z, with handles.
enum class Handle { kNone, kBar, kKnob, kEdgePull };

Handle RandomHandle(Rng* rng) {
  return static_cast<Handle>(ChooseIndex(rng, {0.12, 0.5, 0.26, 0.12}));
}

struct Front {
  float x0, x1, y0, y1;
  bool vertical_handle = false;  // Doors: a vertical bar beside the opening edge.
  float handle_x = 0.0f, handle_y = 0.0f;
};

// A drawer front with a centred handle, in its upper part when the drawer is deep.
Front DrawerFront(float x0, float x1, float y0, float y1) {
  Front front{x0, x1, y0, y1};
  front.handle_x = 0.5f * (x0 + x1);
  front.handle_y = y1 - y0 < 0.25f ? 0.5f * (y0 + y1) : y1 - 0.3f * (y1 - y0);
  return front;
}

// A door hinged on the left (handle near its right edge) or on the right. The handle sits near
// the top of a low door and at about 0.9-1 m above the door's bottom on a tall one.
Front DoorFront(float x0, float x1, float y0, float y1, bool hinge_left) {
  Front front{x0, x1, y0, y1};
  front.vertical_handle = true;
  const float inset = std::min(0.05f, 0.2f * (x1 - x0));
  front.handle_x = hinge_left ? x1 - inset : x0 + inset;
  const float middle = 0.5f * (y0 + y1);
  front.handle_y = std::max(middle, std::min(y1 - 0.12f, std::max(middle, y0 + 0.9f)));
  return front;
}

void AddHandle(const Front& front, float front_z, Handle handle, ModelBuilder* builder) {
  const float standoff = 0.028f;
  switch (handle) {
    case Handle::kNone:
      return;
    case Handle::kBar: {
      const float length = front.vertical_handle ? std::min(0.3f, 0.4f * (front.y1 - front.y0))
                                                 : std::min(0.3f, 0.45f * (front.x1 - front.x0));
      const Vector3f axis = front.vertical_handle ? Vector3f::UnitY() : Vector3f::UnitX();
      const Vector3f center(front.handle_x, front.handle_y, front_z - standoff);
      builder->Add(
          Rod(center - 0.5f * length * axis, center + 0.5f * length * axis, 0.006f, kRodSides));
      for (float side : {-1.0f, 1.0f}) {
        const Vector3f foot = center + side * (0.5f * length - 0.012f) * axis;
        builder->Add(Rod(foot + Vector3f(0, 0, standoff + 0.002f), foot, 0.005f, kRodSides));
      }
      return;
    }
    case Handle::kKnob:
      builder->Add(Rod({front.handle_x, front.handle_y, front_z + 0.002f},
                       {front.handle_x, front.handle_y, front_z - 0.026f}, 0.013f, kRodSides));
      return;
    case Handle::kEdgePull: {
      const float half = std::min(0.12f, 0.3f * (front.x1 - front.x0));
      const float cx = front.vertical_handle ? front.handle_x : 0.5f * (front.x0 + front.x1);
      builder->Add(BoxFromTo(cx - half, cx + half, front.y1 - 0.014f, front.y1, front_z - 0.022f,
                             front_z + 0.001f));
      return;
    }
  }
}

// Adds the front slab (with `gap` left around it) and its handle. The carcass face is at
// z = face_z; the front occupies [face_z - thickness, face_z].
void AddFront(const Front& front, float face_z, float thickness, float gap, Handle handle,
              ModelBuilder* builder) {
  const float g = 0.5f * gap;
  builder->Add(BoxFromTo(front.x0 + g, front.x1 - g, front.y0 + g, front.y1 - g, face_z - thickness,
                         face_z + 0.001f));
  AddHandle(front, face_z - thickness, handle, builder);
}

// A carcass of panels (sides, bottom, top, back) spanning x in [-w/2, w/2], y in [y0, y1],
// z in [-d/2, d/2]; its back panel is at +Z and its front is open.
void AddCarcass(float width, float depth, float y0, float y1, float panel, ModelBuilder* builder) {
  const float hw = 0.5f * width, hd = 0.5f * depth;
  builder->Add(BoxFromTo(-hw, -hw + panel, y0, y1, -hd, hd));
  builder->Add(BoxFromTo(hw - panel, hw, y0, y1, -hd, hd));
  builder->Add(BoxFromTo(-hw + panel, hw - panel, y0, y0 + panel, -hd, hd));
  builder->Add(BoxFromTo(-hw + panel, hw - panel, y1 - panel, y1, -hd, hd));
  builder->Add(BoxFromTo(-hw + panel, hw - panel, y0 + panel, y1 - panel, hd - panel, hd));
}

// A plinth recessed at the front (a toe kick) under a carcass.
void AddRecessedPlinth(float width, float depth, float height, float recess,
                       ModelBuilder* builder) {
  builder->Add(BoxFromTo(-0.5f * width + 0.01f, 0.5f * width - 0.01f, 0.0f, height + 0.002f,
                         -0.5f * depth + recess, 0.5f * depth - 0.01f));
}

// An open container around the Y axis: the outer wall from `bottom` (y = 0) to `top`
// (y = height) with an optional outward lip at the rim, then the cavity from `cavity_top` at the
// rim down to `cavity_bottom` at y = floor_y, its centre shifted by `cavity_offset_x` (a bath's
// basin).
struct ContainerSpec {
  RoundedRect bottom;
  RoundedRect top;
  float height = 0.5f;
  float lip = 0.0f;
  float lip_height = 0.0f;
  RoundedRect cavity_top;
  RoundedRect cavity_bottom;
  float floor_y = 0.01f;
  float cavity_offset_x = 0.0f;
};

// A container with walls of constant thickness.
ContainerSpec ThinWalledContainer(const RoundedRect& bottom, const RoundedRect& top, float height,
                                  float wall, float floor_thickness) {
  ContainerSpec spec;
  spec.bottom = bottom;
  spec.top = top;
  spec.height = height;
  spec.cavity_top = top.Inset(wall);
  spec.cavity_bottom = Lerp(bottom, top, floor_thickness / height).Inset(wall);
  spec.floor_y = floor_thickness;
  return spec;
}

TriangleMesh OpenContainer(const ContainerSpec& spec, int segments_per_corner) {
  std::vector<LoftSection> sections = {{spec.bottom, 0.0f}};
  if (spec.lip > 0.0f) {
    const float lip_y = spec.height - spec.lip_height;
    const RoundedRect lip_outline = spec.top.Inset(-spec.lip);
    sections.push_back({Lerp(spec.bottom, spec.top, lip_y / spec.height), lip_y});
    sections.push_back({lip_outline, lip_y});
    sections.push_back({lip_outline, spec.height});
  } else {
    sections.push_back({spec.top, spec.height});
  }
  sections.push_back({spec.cavity_top, spec.height, spec.cavity_offset_x});
  sections.push_back({spec.cavity_bottom, spec.floor_y, spec.cavity_offset_x});
  return Loft(sections, segments_per_corner);
}

// A solid of revolution about the Y axis through (radius, y) profile points.
TriangleMesh Lathe(const std::vector<std::pair<float, float>>& profile, int segments_per_corner,
                   bool cyclic = false, float center_x = 0.0f, float center_z = 0.0f) {
  std::vector<LoftSection> sections;
  for (const auto& [radius, y] : profile) {
    sections.push_back({RoundedRect::Circle(radius), y, center_x, center_z});
  }
  return Loft(sections, segments_per_corner, cyclic);
}

// A lamp shade: a thin open frustum (ring-shaped solid) from y0 to y1.
TriangleMesh ShadeShell(const RoundedRect& bottom, const RoundedRect& top, float y0, float y1,
                        float thickness, int segments_per_corner) {
  return Loft({{bottom, y0}, {top, y1}, {top.Inset(thickness), y1}, {bottom.Inset(thickness), y0}},
              segments_per_corner, /*cyclic_profile=*/true);
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Chairs (03001627): four legs, swivel base with a five-spoke star, sled runners or a pedestal;
// solid, padded, vertically slatted or ladder backs; with or without arms. A few backless stools
// with four identical legs are 4-fold symmetric, as in the real data.
namespace {

enum class ChairBase { kLegs, kSwivel, kSled, kPedestal };
enum class ChairBack { kSolid, kPadded, kSlatted, kLadder };

struct ChairFrame {
  float seat_width, seat_depth, seat_bottom, seat_top;
  float back_height, back_thickness, back_tilt;
  ChairBase base;
};

// Each base returns a detail tag for the variant.
std::string AddFourLegBase(const ChairFrame& c, Rng* rng, ModelBuilder* b) {
  const LegStyle style = RandomLegStyle(rng, 0.025, 0.05, 0.04);
  const float inset = Uniform(rng, 0.015, 0.045) + 0.5f * style.thickness;
  const float lx = 0.5f * c.seat_width - inset, lz = 0.5f * c.seat_depth - inset;
  const float top = c.seat_bottom + 0.005f;
  for (float sx : {-1.0f, 1.0f}) {
    for (float sz : {-1.0f, 1.0f}) b->Add(Leg(sx * lx, sz * lz, top, style));
  }
  if (rng->Bernoulli(0.35)) {  // Side stretchers and a front rung.
    const float y = Uniform(rng, 0.1, 0.2), r = 0.5f * Uniform(rng, 0.014, 0.022);
    for (float sx : {-1.0f, 1.0f}) b->Add(Rod({sx * lx, y, -lz}, {sx * lx, y, lz}, r, kRodSides));
    b->Add(Rod({-lx, y + 0.04f, -lz}, {lx, y + 0.04f, -lz}, r, kRodSides));
  }
  return style.round ? "round_legs" : "square_legs";
}

std::string AddSwivelBase(const ChairFrame& c, Rng* rng, ModelBuilder* b) {
  const float radius = Uniform(rng, 0.26, 0.33), hub_y = Uniform(rng, 0.08, 0.11);
  const bool casters = rng->Bernoulli(0.8);
  const float foot_y = casters ? 0.065f : 0.03f;
  b->Add(Cylinder({0, hub_y - 0.03f, 0}, 0.045f, 0.05f, kRoundSides));
  b->Add(Cylinder({0, hub_y, 0}, Uniform(rng, 0.02, 0.03), c.seat_bottom - 0.04f - hub_y,
                  kRoundSides));
  b->Add(BoxFromTo(-0.1f, 0.1f, c.seat_bottom - 0.05f, c.seat_bottom + 0.002f, -0.12f, 0.1f));
  for (int k = 0; k < 5; ++k) {  // A spoke points to the front (-Z).
    const float angle = -0.5f * kPi + 2.0f * kPi * k / 5.0f;
    const Vector3f dir(std::cos(angle), 0.0f, std::sin(angle));
    const Vector3f tip = radius * dir + Vector3f(0, foot_y, 0);
    b->Add(Rod(Vector3f(0, hub_y, 0), tip, 0.018f, kRodSides));
    if (casters) {
      const Vector3f side(-dir.z(), 0.0f, dir.x());
      const Vector3f wheel = tip + Vector3f(0, -0.04f, 0) + 0.02f * dir;
      b->Add(Rod(wheel - 0.012f * side, wheel + 0.012f * side, 0.025f, kRodSides));
      b->Add(Rod(tip, wheel, 0.008f, kRodSides));
    }
  }
  return casters ? "casters" : "glides";
}

std::string AddSledBase(const ChairFrame& c, Rng* rng, ModelBuilder* b) {
  const float r = Uniform(rng, 0.009, 0.014), x = 0.5f * c.seat_width - 0.02f;
  const float hd = 0.5f * c.seat_depth;
  for (float sx : {-1.0f, 1.0f}) {
    const Points corners = {{sx * x, c.seat_bottom, -hd + 0.05f},
                            {sx * x, r, -hd - 0.02f},
                            {sx * x, r, hd - 0.02f},
                            {sx * x, c.seat_bottom, hd - 0.1f}};
    b->Add(Tube(RoundedPath(corners, 0.06f, 4), r, kRodSides));
  }
  return "tubular";
}

std::string AddPedestalBase(const ChairFrame& c, Rng* rng, ModelBuilder* b) {
  const float foot = Uniform(rng, 0.2, 0.28);
  const bool disc = rng->Bernoulli(0.5);
  if (disc) {
    b->Add(Slab(RoundedRect::Circle(foot), 0.0f, Uniform(rng, 0.02, 0.04), kRoundSides, 0.008f));
  } else {  // A tulip foot flaring into the column.
    b->Add(Lathe({{foot, 0.0f}, {foot, 0.012f}, {0.6f * foot, 0.04f}, {0.2f * foot, 0.12f}},
                 kRoundSides));
  }
  b->Add(Cylinder({0, 0.02f, 0}, Uniform(rng, 0.025, 0.05), c.seat_bottom - 0.015f, kRoundSides));
  return disc ? "disc_foot" : "tulip_foot";
}

// Back parts in the back's own frame: x across, y up from the seat, thickness along z.
TriangleMesh BuildChairBack(const ChairFrame& c, ChairBack style, Rng* rng) {
  TriangleMesh back;
  const float width = c.seat_width * Uniform(rng, 0.82, 1.0), hw = 0.5f * width;
  const float h = c.back_height, t = c.back_thickness;
  const auto post = [&](float x0, float x1, float y0, float y1) {
    back.Append(BoxFromTo(x0, x1, y0, y1, -0.5f * t, 0.5f * t));
  };
  switch (style) {
    case ChairBack::kSolid:
    case ChairBack::kPadded: {
      const bool padded = style == ChairBack::kPadded;
      const float gap = rng->Bernoulli(0.5) ? Uniform(rng, 0.03, 0.1) : 0.0f;
      const float corner = Uniform(rng, 0.01, padded ? 0.14 : 0.1);
      back.Append(PanelXY({0, 0.5f * (gap + h), 0}, hw, 0.5f * (h - gap),
                          std::min(corner, 0.45f * (h - gap)), t, kCornerSides,
                          padded ? 0.35f * t : 0.0f));
      if (gap > 0.0f) {  // Uprights carry a raised back.
        for (float sx : {-1.0f, 1.0f}) {
          const float x = sx * (hw - 0.06f);
          post(x - 0.015f, x + 0.015f, -0.01f, gap + 0.05f);
        }
      }
      break;
    }
    case ChairBack::kSlatted: {
      const float pw = Uniform(rng, 0.025, 0.045), rail = Uniform(rng, 0.05, 0.11);
      post(-hw, -hw + pw, -0.01f, h);
      post(hw - pw, hw, -0.01f, h);
      post(-hw + pw, hw - pw, h - rail, h);
      const float bottom = Uniform(rng, 0.0, 0.08);
      if (bottom > 0.02f) post(-hw + pw, hw - pw, bottom, bottom + 0.03f);
      const int slats = rng->UniformInt(3, 7);
      const float slat_w = Uniform(rng, 0.015, 0.04);
      const float span = width - 2 * pw;
      for (int i = 0; i < slats; ++i) {
        const float x = -hw + pw + span * (i + 0.5f) / slats;
        back.Append(BoxFromTo(x - 0.5f * slat_w, x + 0.5f * slat_w, bottom, h - rail + 0.005f,
                              -0.3f * t, 0.3f * t));
      }
      break;
    }
    case ChairBack::kLadder: {
      const float pw = Uniform(rng, 0.025, 0.045);
      post(-hw, -hw + pw, -0.01f, h);
      post(hw - pw, hw, -0.01f, h);
      const int rails = rng->UniformInt(2, 4);
      const float rail_h = Uniform(rng, 0.04, 0.08);
      for (int i = 0; i < rails; ++i) {
        const float y = h - rail_h - i * (0.7f * h - rail_h) / std::max(1, rails - 1);
        post(-hw + pw - 0.002f, hw - pw + 0.002f, y, y + rail_h);
      }
      break;
    }
  }
  return back;
}

void AddChairArms(const ChairFrame& c, Rng* rng, ModelBuilder* b) {
  // Arms stay below the top of the back.
  const float arm_top =
      std::min(c.seat_top + Uniform(rng, 0.17, 0.26), c.seat_top + c.back_height - 0.08f);
  const float arm_w = Uniform(rng, 0.04, 0.08), hd = 0.5f * c.seat_depth;
  const float x0 = 0.5f * c.seat_width - 0.01f, front = -hd + Uniform(rng, 0.0, 0.07);
  if (c.base == ChairBase::kSled) {  // Tubular arms continuing the sled's look.
    const float r = 0.012f, x = x0 + 0.5f * arm_w;
    const Points corners = {{x, c.seat_top - 0.02f, hd - 0.08f},
                            {x, arm_top, hd - 0.08f},
                            {x, arm_top, front},
                            {x, c.seat_bottom, front}};
    b->AddMirrored(Tube(RoundedPath(corners, 0.05f, 3), r, kRodSides));
    return;
  }
  TriangleMesh arm =
      BoxFromTo(x0, x0 + arm_w, arm_top - 0.03f, arm_top, front, hd - c.back_thickness);
  const bool front_post = c.base == ChairBase::kLegs;
  const float post_z = front_post ? front + 0.03f : 0.5f * (front + hd - c.back_thickness);
  const float xc = x0 + 0.5f * arm_w;
  arm.Append(BoxFromTo(xc - 0.015f, xc + 0.015f, c.seat_bottom, arm_top - 0.01f, post_z - 0.02f,
                       post_z + 0.02f));
  b->AddMirrored(arm);
}

// A backless stool: square or round seat on four identical legs, optionally with a foot ring.
GeneratedShape GenerateStool(Rng* rng) {
  ModelBuilder b("chair");
  b.Tag("stool");
  const bool round = rng->Bernoulli(0.5);
  b.Tag(round ? "round" : "square");
  const float half = Uniform(rng, 0.15, 0.21), height = Uniform(rng, 0.45, 0.78);
  const float thickness = Uniform(rng, 0.03, 0.06);
  const RoundedRect seat =
      round ? RoundedRect::Circle(half) : RoundedRect{half, half, Uniform(rng, 0.005, 0.05)};
  b.Add(Slab(seat, height - thickness, height, kRoundSides, Uniform(rng, 0.0, 0.012)));
  const LegStyle style = RandomLegStyle(rng, 0.025, 0.045, 0.06);
  const float a = (round ? 0.62f : 0.78f) * half;
  b.AddWithQuarterTurns(Leg(a, a, height - thickness + 0.005f, style));
  if (height > 0.6f && rng->Bernoulli(0.7)) {  // Foot rest: four identical rungs.
    const float y = Uniform(rng, 0.2, 0.32), r = 0.009f;
    const float reach = a + style.splay * (1.0f - y / height);  // Where the legs are at y.
    b.AddWithQuarterTurns(Rod({-reach, y, reach}, {reach, y, reach}, r, kRodSides));
    b.Tag("footrest");
  }
  b.SetSymmetry(Symmetry::kRotate4);
  return b.Finish();
}

GeneratedShape GenerateChair(Rng* rng) {
  if (rng->Bernoulli(0.04)) return GenerateStool(rng);
  ModelBuilder b("chair");
  ChairFrame c;
  c.base = static_cast<ChairBase>(ChooseIndex(rng, {0.5, 0.3, 0.12, 0.08}));
  const ChairBack back = static_cast<ChairBack>(ChooseIndex(
      rng, c.base == ChairBase::kSwivel ? std::initializer_list<double>{0.3, 0.6, 0.05, 0.05}
                                        : std::initializer_list<double>{0.35, 0.15, 0.3, 0.2}));
  const bool arms = rng->Bernoulli(c.base == ChairBase::kSwivel ? 0.55 : 0.3);
  c.seat_width = Uniform(rng, 0.4, 0.6);
  c.seat_depth = Uniform(rng, 0.4, 0.56);
  const float seat_height = Uniform(rng, 0.4, 0.5), seat_thickness = Uniform(rng, 0.03, 0.09);
  c.seat_bottom = seat_height - seat_thickness;
  c.seat_top = seat_height;
  c.back_height = Uniform(rng, 0.3, 0.55);
  c.back_thickness =
      back == ChairBack::kPadded ? Uniform(rng, 0.05, 0.1) : Uniform(rng, 0.02, 0.045);
  c.back_tilt = Uniform(rng, 0.0, 0.25);

  const RoundedRect seat{0.5f * c.seat_width, 0.5f * c.seat_depth,
                         Uniform(rng, 0.005, std::min(0.1f, 0.3f * c.seat_depth))};
  b.Add(Slab(seat, c.seat_bottom, seat_height, kCornerSides,
             back == ChairBack::kPadded ? 0.012f : 0.0f));
  const bool cushion = rng->Bernoulli(0.3);
  if (cushion) {
    c.seat_top += Uniform(rng, 0.03, 0.06);
    b.Add(Slab(seat.Inset(0.012f), seat_height - 0.002f, c.seat_top, kCornerSides, 0.015f));
  }
  static const char* kBaseNames[] = {"legs", "swivel", "sled", "pedestal"};
  static const char* kBackNames[] = {"solid", "padded", "slatted", "ladder"};
  b.Tag(arms ? "arms" : "no_arms");
  b.Tag(kBaseNames[static_cast<int>(c.base)]);
  b.Tag(kBackNames[static_cast<int>(back)]);
  switch (c.base) {
    case ChairBase::kLegs:
      b.Tag(AddFourLegBase(c, rng, &b));
      break;
    case ChairBase::kSwivel:
      b.Tag(AddSwivelBase(c, rng, &b));
      break;
    case ChairBase::kSled:
      b.Tag(AddSledBase(c, rng, &b));
      break;
    case ChairBase::kPedestal:
      b.Tag(AddPedestalBase(c, rng, &b));
      break;
  }
  if (cushion) b.Tag("cushion");
  TriangleMesh back_mesh = BuildChairBack(c, back, rng);
  // The back leans backwards (towards +Z) about its bottom edge at the seat's back.
  TransformPart(RotationX(c.back_tilt),
                {0.0f, c.seat_top - 0.01f, 0.5f * c.seat_depth - 0.5f * c.back_thickness},
                &back_mesh);
  b.Add(back_mesh);
  if (arms) AddChairArms(c, rng, &b);
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Tables (04379243): rectangular, oval, square and round tops; four legs, panel ends, twin or
// single pedestals, cross bases and tripods; aprons, lower shelves and stretchers; desks with a
// drawer pedestal, a modesty panel or an L-shaped top. Label frequencies follow the real tables
// (about 48% 2-fold, 16% 4-fold, 5% rotation-invariant, the rest asymmetric).
namespace {

enum class TableKind {
  // 2-fold.
  kRectLegs,
  kRectPanelEnds,
  kOvalLegs,
  kRectTwinPedestal,
  // 4-fold.
  kSquareLegs,
  kRoundLegs,
  kSquarePedestal,
  kRoundCrossBase,
  // Rotation-invariant.
  kRoundPedestal,
  // Asymmetric.
  kDeskDrawers,
  kDeskModesty,
  kRoundTripod,
  kCornerDesk,
};

enum class TableUse { kDining, kCoffee, kSide, kCounter };

struct TableTop {
  float height;  // Top surface above the floor.
  float thickness;
  float half_x, half_z;
  float Underside() const { return height - thickness; }
};

TableUse RandomTableUse(Rng* rng) {
  return static_cast<TableUse>(ChooseIndex(rng, {0.6, 0.2, 0.15, 0.05}));
}

float TableHeight(TableUse use, Rng* rng) {
  switch (use) {
    case TableUse::kDining:
      return Uniform(rng, 0.7, 0.78);
    case TableUse::kCoffee:
      return Uniform(rng, 0.36, 0.5);
    case TableUse::kSide:
      return Uniform(rng, 0.5, 0.66);
    case TableUse::kCounter:
      return Uniform(rng, 0.9, 1.05);
  }
  return 0.74f;
}

// Width of a rectangular top, or side of a square one, by use.
float TableSpan(TableUse use, bool square, Rng* rng) {
  switch (use) {
    case TableUse::kDining:
      return square ? Uniform(rng, 0.7, 1.1) : Uniform(rng, 1.0, 1.9);
    case TableUse::kCoffee:
      return square ? Uniform(rng, 0.6, 1.0) : Uniform(rng, 0.8, 1.3);
    case TableUse::kSide:
      return square ? Uniform(rng, 0.4, 0.6) : Uniform(rng, 0.5, 0.8);
    case TableUse::kCounter:
      return square ? Uniform(rng, 0.6, 0.9) : Uniform(rng, 1.0, 1.8);
  }
  return 1.0f;
}

// A rectangular top clearly longer along X than deep, so it is 2-fold but never 4-fold.
TableTop RectTop(TableUse use, Rng* rng) {
  TableTop top;
  top.height = TableHeight(use, rng);
  top.thickness = Uniform(rng, 0.02, 0.05);
  const float width = TableSpan(use, false, rng);
  top.half_x = 0.5f * width;
  top.half_z = 0.5f * std::clamp(width * Uniform(rng, 0.45, 0.72), 0.38f, 1.0f);
  return top;
}

TableTop SquareTop(TableUse use, Rng* rng) {
  TableTop top;
  top.height = TableHeight(use, rng);
  top.thickness = Uniform(rng, 0.02, 0.05);
  top.half_x = top.half_z = 0.5f * TableSpan(use, true, rng);
  return top;
}

void AddTopSlab(const TableTop& top, float corner_radius, int sides, Rng* rng, ModelBuilder* b) {
  const float bevel = rng->Bernoulli(0.3) ? 0.3f * top.thickness : 0.0f;
  b->Add(Slab({top.half_x, top.half_z, corner_radius}, top.Underside(), top.height, sides, bevel));
}

// Rails under the top between legs at (+-lx, +-lz), arranged 2-fold.
void AddApronHalfTurn(float lx, float lz, float top_y, float height, ModelBuilder* b) {
  b->AddWithHalfTurn(BoxFromTo(-lx, lx, top_y - height, top_y + 0.002f, lz - 0.01f, lz + 0.01f));
  b->AddWithHalfTurn(BoxFromTo(lx - 0.01f, lx + 0.01f, top_y - height, top_y + 0.002f, -lz, lz));
}

// Four legs at (+-lx, +-lz) placed as two half-turn pairs, with optional apron, lower shelf or
// H stretcher: everything 2-fold.
std::string AddFourLegsHalfTurn(const TableTop& top, float lx, float lz, const LegStyle& style,
                                Rng* rng, ModelBuilder* b) {
  const float leg_top = top.Underside() + 0.005f;
  b->AddWithHalfTurn(Leg(lx, lz, leg_top, style));
  b->AddWithHalfTurn(Leg(-lx, lz, leg_top, style));
  std::string extras = style.round ? "round_legs" : "square_legs";
  if (rng->Bernoulli(0.55)) {
    AddApronHalfTurn(lx, lz, top.Underside(), Uniform(rng, 0.05, 0.1), b);
    extras += "/apron";
  }
  const int lower = ChooseIndex(rng, {0.55, 0.25, 0.2});
  const float y = Uniform(rng, 0.1, std::min(0.25f, 0.4f * top.height));
  if (lower == 1) {  // A lower shelf between the legs (centred, so 2-fold by itself).
    b->Add(BoxFromTo(-lx, lx, y, y + 0.02f, -lz, lz));
    extras += "/shelf";
  } else if (lower == 2) {  // An H stretcher.
    b->AddWithHalfTurn(BoxFromTo(lx - 0.012f, lx + 0.012f, y, y + 0.025f, -lz, lz));
    b->Add(BoxFromTo(-lx, lx, y, y + 0.025f, -0.012f, 0.012f));
    extras += "/stretcher";
  }
  return extras;
}

void BuildRectTable(TableKind kind, Rng* rng, ModelBuilder* b) {
  const TableUse use = RandomTableUse(rng);
  TableTop top = RectTop(use, rng);
  const bool light = use == TableUse::kSide || use == TableUse::kCoffee;
  const LegStyle style = RandomLegStyle(rng, light ? 0.03 : 0.04, light ? 0.06 : 0.08, 0.05);
  b->Tag(kind == TableKind::kOvalLegs ? "oval" : "rectangular");
  switch (kind) {
    case TableKind::kRectLegs:
    case TableKind::kOvalLegs: {
      const bool oval = kind == TableKind::kOvalLegs;
      const float corner = oval ? top.half_z * Uniform(rng, 0.6, 1.0) : Uniform(rng, 0.002, 0.05);
      AddTopSlab(top, corner, oval ? kSmoothSides : kCornerSides, rng, b);
      // Legs on the diagonal of the rounded corner, `margin` inside the outline.
      const float margin = Uniform(rng, 0.03, 0.1) + 0.5f * style.thickness;
      const float along = std::max(0.0f, corner - margin) * 0.70710678f;
      const float lx = oval ? top.half_x - corner + along : top.half_x - margin;
      const float lz = oval ? top.half_z - corner + along : top.half_z - margin;
      b->Tag("legs");
      b->Tag(AddFourLegsHalfTurn(top, lx, lz, style, rng, b));
      break;
    }
    case TableKind::kRectPanelEnds: {
      AddTopSlab(top, Uniform(rng, 0.002, 0.03), kCornerSides, rng, b);
      const float inset = Uniform(rng, 0.02, 0.12), t = Uniform(rng, 0.025, 0.06);
      const float x = top.half_x - inset - 0.5f * t;
      b->AddWithHalfTurn(BoxFromTo(x - 0.5f * t, x + 0.5f * t, 0.0f, top.Underside() + 0.002f,
                                   -top.half_z + inset, top.half_z - inset));
      b->Tag("panel_ends");
      if (rng->Bernoulli(0.6)) {
        const float y = Uniform(rng, 0.1, 0.3 * top.height);
        b->Add(BoxFromTo(-x, x, y, y + 0.05f, -0.015f, 0.015f));
        b->Tag("stretcher");
      }
      break;
    }
    case TableKind::kRectTwinPedestal: {
      AddTopSlab(top, Uniform(rng, 0.002, 0.05), kCornerSides, rng, b);
      const float x = top.half_x * Uniform(rng, 0.45, 0.65), r = Uniform(rng, 0.03, 0.06);
      TriangleMesh pedestal = Cylinder({x, 0.03f, 0}, r, top.Underside() - 0.028f, kRoundSides);
      pedestal.Append(
          BoxFromTo(x - 0.04f, x + 0.04f, 0.0f, 0.04f, -0.85f * top.half_z, 0.85f * top.half_z));
      b->AddWithHalfTurn(pedestal);
      b->Tag("twin_pedestal");
      break;
    }
    default:
      CAOA_CHECK(false) << "not a rectangular table kind";
  }
  b->SetSymmetry(Symmetry::kRotate2);
}

void BuildFourFoldTable(TableKind kind, Rng* rng, ModelBuilder* b) {
  const TableUse use = RandomTableUse(rng);
  TableTop top = SquareTop(use, rng);
  const bool round = kind == TableKind::kRoundLegs || kind == TableKind::kRoundCrossBase;
  const float corner = round ? top.half_x : Uniform(rng, 0.002, 0.05);
  AddTopSlab(top, corner, round ? kSmoothSides : kCornerSides, rng, b);
  b->Tag(round ? "round" : "square");
  const float underside = top.Underside();
  switch (kind) {
    case TableKind::kSquareLegs:
    case TableKind::kRoundLegs: {
      const LegStyle style = RandomLegStyle(rng, 0.035, 0.07, 0.05);
      const float a = round ? top.half_x * Uniform(rng, 0.42, 0.6)
                            : top.half_x - Uniform(rng, 0.03, 0.09) - 0.5f * style.thickness;
      b->AddWithQuarterTurns(Leg(a, a, underside + 0.005f, style));
      b->Tag("legs");
      if (!round && rng->Bernoulli(0.55)) {
        b->AddWithQuarterTurns(BoxFromTo(-a, a, underside - Uniform(rng, 0.05, 0.1),
                                         underside + 0.002f, a - 0.01f, a + 0.01f));
        b->Tag("apron");
      }
      const int lower = ChooseIndex(rng, {0.6, 0.25, 0.15});
      const float y = Uniform(rng, 0.1, std::min(0.25f, 0.4f * top.height));
      if (lower == 1) {
        b->Add(round ? Slab(RoundedRect::Circle(a * 1.05f), y, y + 0.02f, kSmoothSides)
                     : BoxFromTo(-a, a, y, y + 0.02f, -a, a));
        b->Tag("shelf");
      } else if (lower == 2) {  // X stretcher: one diagonal rail and its quarter-turn copy.
        const TriangleMesh rail = OrientedBox({0.0f, y + 0.0125f, 0.0f}, RotationY(0.25f * kPi),
                                              {a * 1.41421356f, 0.0125f, 0.012f});
        b->Add(rail);
        b->Add(RotatedY90(rail));
        b->Tag("cross_stretcher");
      }
      break;
    }
    case TableKind::kSquarePedestal: {
      const float c = Uniform(rng, 0.04, 0.1), foot = top.half_x * Uniform(rng, 0.45, 0.7);
      b->Add(BoxFromTo(-c, c, 0.03f, underside + 0.002f, -c, c));
      b->Add(BoxFromTo(-foot, foot, 0.0f, 0.035f, -foot, foot));
      b->Tag("pedestal");
      break;
    }
    case TableKind::kRoundCrossBase: {
      const float foot = top.half_x * Uniform(rng, 0.6, 0.85), w = Uniform(rng, 0.03, 0.06);
      b->Add(Cylinder({0, 0.03f, 0}, Uniform(rng, 0.035, 0.07), underside - 0.028f, kRoundSides));
      const TriangleMesh bar = BoxFromTo(-foot, foot, 0.0f, Uniform(rng, 0.04, 0.08), -w, w);
      b->Add(bar);
      b->Add(RotatedY90(bar));
      b->Tag("cross_base");
      break;
    }
    default:
      CAOA_CHECK(false) << "not a 4-fold table kind";
  }
  b->SetSymmetry(Symmetry::kRotate4);
}

void BuildRoundPedestalTable(Rng* rng, ModelBuilder* b) {
  const TableUse use = RandomTableUse(rng);
  TableTop top = SquareTop(use, rng);
  AddTopSlab(top, top.half_x, kSmoothSides, rng, b);
  const float underside = top.Underside(), column = Uniform(rng, 0.035, 0.08);
  const float foot = top.half_x * Uniform(rng, 0.45, 0.7);
  b->Add(Cylinder({0, 0.02f, 0}, column, underside - 0.018f, kSmoothSides));
  if (rng->Bernoulli(0.5)) {
    b->Add(Slab(RoundedRect::Circle(foot), 0.0f, Uniform(rng, 0.02, 0.05), kSmoothSides, 0.01f));
    b->Tag("round/pedestal/disc_foot");
  } else {
    b->Add(
        Lathe({{foot, 0.0f}, {foot, 0.015f}, {0.55f * foot, 0.06f}, {column, 0.2f}}, kSmoothSides));
    b->Tag("round/pedestal/tulip_foot");
  }
  b->SetSymmetry(Symmetry::kRotateInf);
}

// A drawer pedestal under one end of a desk, its drawers facing the front (-Z).
void AddDrawerPedestal(float x_inner, float x_outer, float top_y, float half_z, Rng* rng,
                       ModelBuilder* b) {
  const float x0 = std::min(x_inner, x_outer), x1 = std::max(x_inner, x_outer);
  const float face_z = -half_z + 0.02f, plinth = Uniform(rng, 0.0, 0.08);
  b->Add(BoxFromTo(x0, x1, 0.0f, top_y + 0.002f, face_z, half_z - 0.02f));
  const int drawers = rng->UniformInt(2, 4);
  const Handle handle = RandomHandle(rng);
  const float step = (top_y - plinth) / drawers;
  for (int i = 0; i < drawers; ++i) {
    AddFront(DrawerFront(x0, x1, plinth + i * step, plinth + (i + 1) * step), face_z, 0.018f,
             0.004f, handle, b);
  }
}

void BuildAsymmetricTable(TableKind kind, Rng* rng, ModelBuilder* b) {
  switch (kind) {
    case TableKind::kDeskDrawers:
    case TableKind::kDeskModesty: {
      TableTop top = RectTop(TableUse::kDining, rng);
      top.half_x = std::max(top.half_x, 0.55f);
      AddTopSlab(top, Uniform(rng, 0.002, 0.02), kCornerSides, rng, b);
      const float underside = top.Underside(), t = Uniform(rng, 0.025, 0.05);
      const float side = rng->Bernoulli(0.5) ? 1.0f : -1.0f;
      b->Tag("desk");
      if (kind == TableKind::kDeskDrawers) {
        const float width = Uniform(rng, 0.35, std::min(0.48f, 0.8f * top.half_x));
        AddDrawerPedestal(side * (top.half_x - 0.02f - width), side * (top.half_x - 0.02f),
                          underside, top.half_z, rng, b);
        b->Tag("drawer_pedestal");
        const float x = -side * (top.half_x - 0.05f);
        if (rng->Bernoulli(0.5)) {
          const LegStyle style = RandomLegStyle(rng, 0.035, 0.06, 0.0);
          for (float sz : {-1.0f, 1.0f})
            b->Add(Leg(x, sz * (top.half_z - 0.05f), underside, style));
        } else {
          b->Add(BoxFromTo(x - 0.5f * t, x + 0.5f * t, 0.0f, underside + 0.002f,
                           -top.half_z + 0.03f, top.half_z - 0.03f));
        }
      } else {
        const float x = top.half_x - 0.03f - 0.5f * t;
        b->AddWithHalfTurn(BoxFromTo(x - 0.5f * t, x + 0.5f * t, 0.0f, underside + 0.002f,
                                     -top.half_z + 0.03f, top.half_z - 0.03f));
      }
      if (kind == TableKind::kDeskModesty || rng->Bernoulli(0.5)) {  // At the back (+Z).
        const float z = top.half_z - Uniform(rng, 0.03, 0.12);
        b->Add(BoxFromTo(-top.half_x + 0.04f, top.half_x - 0.04f,
                         underside - Uniform(rng, 0.25, 0.45), underside + 0.002f, z - 0.01f,
                         z + 0.01f));
        b->Tag("modesty_panel");
      }
      break;
    }
    case TableKind::kRoundTripod: {
      TableTop top = SquareTop(RandomTableUse(rng), rng);
      AddTopSlab(top, top.half_x, kSmoothSides, rng, b);
      const float r_top = top.half_x * Uniform(rng, 0.3, 0.55);
      const float r_foot = r_top + Uniform(rng, 0.0, 0.12), radius = Uniform(rng, 0.018, 0.035);
      for (int k = 0; k < 3; ++k) {  // One leg at the back, two at the front.
        const float angle = 0.5f * kPi + 2.0f * kPi * k / 3.0f;
        const Vector3f dir(std::cos(angle), 0.0f, std::sin(angle));
        b->Add(Rod(r_foot * dir, r_top * dir + Vector3f(0, top.Underside() + 0.005f, 0), radius,
                   kRodSides));
      }
      b->Tag("round/tripod");
      break;
    }
    case TableKind::kCornerDesk: {
      const float height = TableHeight(TableUse::kDining, rng), t = Uniform(rng, 0.02, 0.04);
      const float hw = 0.5f * Uniform(rng, 1.2, 1.8), hd = 0.5f * Uniform(rng, 1.1, 1.6);
      const float main_depth = Uniform(rng, 0.55, 0.75), return_width = Uniform(rng, 0.5, 0.7);
      const float s = rng->Bernoulli(0.5) ? 1.0f : -1.0f;  // Side of the return.
      const float y0 = height - t;
      b->Add(BoxFromTo(-hw, hw, y0, height, hd - main_depth, hd));
      b->Add(BoxFromTo(s * hw, s * (hw - return_width), y0, height, -hd, hd - main_depth + 0.001f));
      const LegStyle style = RandomLegStyle(rng, 0.04, 0.06, 0.0);
      const float e = 0.05f;
      for (const Eigen::Vector2f& p :
           {Eigen::Vector2f(-hw + e, hd - e), Eigen::Vector2f(hw - e, hd - e),
            Eigen::Vector2f(-s * (hw - e), hd - main_depth + e),
            Eigen::Vector2f(s * (hw - e), -hd + e),
            Eigen::Vector2f(s * (hw - return_width + e), -hd + e)}) {
        b->Add(Leg(p.x(), p.y(), y0 + 0.003f, style));
      }
      b->Tag("corner_desk");
      break;
    }
    default:
      CAOA_CHECK(false) << "not an asymmetric table kind";
  }
  b->SetSymmetry(Symmetry::kNone);
}

GeneratedShape GenerateTable(Rng* rng) {
  ModelBuilder b("table");
  const TableKind kind = static_cast<TableKind>(ChooseIndex(
      rng, {0.28, 0.08, 0.07, 0.05, 0.08, 0.04, 0.02, 0.02, 0.06, 0.12, 0.08, 0.05, 0.05}));
  switch (kind) {
    case TableKind::kRectLegs:
    case TableKind::kRectPanelEnds:
    case TableKind::kOvalLegs:
    case TableKind::kRectTwinPedestal:
      BuildRectTable(kind, rng, &b);
      break;
    case TableKind::kSquareLegs:
    case TableKind::kRoundLegs:
    case TableKind::kSquarePedestal:
    case TableKind::kRoundCrossBase:
      BuildFourFoldTable(kind, rng, &b);
      break;
    case TableKind::kRoundPedestal:
      BuildRoundPedestalTable(rng, &b);
      break;
    default:
      BuildAsymmetricTable(kind, rng, &b);
  }
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Sofas (04256520): straight sofas of one to four seats and L-shaped ones with a chaise, with
// box or rolled arms or none, seat and back cushions, legs or a plinth; a few backless ottomans
// (2-fold).
namespace {

GeneratedShape GenerateOttoman(Rng* rng) {
  ModelBuilder b("sofa");
  b.Tag("ottoman");
  const float width = Uniform(rng, 0.6, 1.3), height = Uniform(rng, 0.36, 0.46);
  const float hw = 0.5f * width, hd = 0.5f * width * Uniform(rng, 0.45, 0.7);
  const float leg = rng->Bernoulli(0.6) ? Uniform(rng, 0.04, 0.12) : 0.0f;
  b.Add(Slab({hw, hd, Uniform(rng, 0.01, 0.08)}, leg, height, kCornerSides,
             Uniform(rng, 0.01, 0.04)));
  if (leg > 0.0f) {
    const LegStyle style = RandomLegStyle(rng, 0.03, 0.05, 0.0);
    b.AddWithHalfTurn(Leg(hw - 0.05f, hd - 0.05f, leg + 0.01f, style));
    b.AddWithHalfTurn(Leg(-(hw - 0.05f), hd - 0.05f, leg + 0.01f, style));
    b.Tag("legs");
  }
  b.SetSymmetry(Symmetry::kRotate2);
  return b.Finish();
}

struct SofaFrame {
  float half_width, inner_half_width, half_depth;
  float base_y, seat_y, cushion_thickness, back_top, back_thickness, cushion_width;
  int seats;
};

void AddSofaCushions(const SofaFrame& f, Rng* rng, ModelBuilder* b) {
  const float seat_depth = 2 * f.half_depth - f.back_thickness;
  for (int i = 0; i < f.seats; ++i) {
    const float x = -f.inner_half_width + (i + 0.5f) * f.cushion_width;
    b->Add(Slab({0.5f * f.cushion_width - 0.004f, 0.5f * seat_depth - 0.01f, 0.04f},
                f.seat_y - f.cushion_thickness, f.seat_y, kCornerSides, 0.03f, x,
                -0.5f * f.back_thickness));
  }
  if (!rng->Bernoulli(0.6)) return;
  b->Tag("back_cushions");
  const float thickness = Uniform(rng, 0.12, 0.2), tilt = Uniform(rng, 0.08, 0.25);
  const float height = f.back_top - f.seat_y + Uniform(rng, -0.06, 0.06);
  for (int i = 0; i < f.seats; ++i) {
    TriangleMesh cushion = PanelXY({0, 0.5f * height, 0}, 0.5f * f.cushion_width - 0.008f,
                                   0.5f * height, 0.05f, thickness, kCornerSides, 0.3f * thickness);
    TransformPart(RotationX(tilt),
                  {-f.inner_half_width + (i + 0.5f) * f.cushion_width, f.seat_y - 0.01f,
                   f.half_depth - f.back_thickness - 0.5f * thickness},
                  &cushion);
    b->Add(cushion);
  }
}

// One arm at x > 0 (box, optionally rolled on top), from the back to the front.
TriangleMesh SofaArm(const SofaFrame& f, float arm_height, bool rolled, float front_z) {
  TriangleMesh arm = BoxFromTo(f.inner_half_width - 0.002f, f.half_width, f.base_y, arm_height,
                               front_z, f.half_depth - 0.5f * f.back_thickness);
  if (rolled) {
    const float arm_width = f.half_width - f.inner_half_width;
    const float x = 0.5f * (f.inner_half_width + f.half_width);
    arm.Append(Rod({x, arm_height, front_z - 0.01f},
                   {x, arm_height, f.half_depth - 0.5f * f.back_thickness}, 0.55f * arm_width,
                   kRoundSides));
  }
  return arm;
}

GeneratedShape GenerateSofa(Rng* rng) {
  const int kind = ChooseIndex(rng, {0.77, 0.18, 0.05});  // Straight, L-shaped, ottoman.
  if (kind == 2) return GenerateOttoman(rng);
  ModelBuilder b("sofa");
  const bool l_shaped = kind == 1;
  SofaFrame f;
  f.seats = (l_shaped ? 2 : 1) + ChooseIndex(rng, {0.12, 0.3, 0.45, 0.13});
  f.cushion_width = Uniform(rng, 0.5, 0.68);
  const bool arms = rng->Bernoulli(0.85);
  const float arm_width = arms ? Uniform(rng, 0.08, 0.25) : 0.0f;
  f.inner_half_width = 0.5f * f.seats * f.cushion_width;
  f.half_width = f.inner_half_width + arm_width;
  f.half_depth = 0.5f * Uniform(rng, 0.78, 1.0);
  f.seat_y = Uniform(rng, 0.38, 0.46);
  f.cushion_thickness = Uniform(rng, 0.08, 0.16);
  f.back_top = Uniform(rng, 0.68, 0.95);
  f.back_thickness = Uniform(rng, 0.12, 0.25);
  const bool legs = rng->Bernoulli(0.55);
  f.base_y = legs ? Uniform(rng, 0.04, 0.15) : Uniform(rng, 0.0, 0.04);
  b.Tag(l_shaped ? "l_shaped" : "straight");
  b.Tag(std::to_string(f.seats) + "_seats");
  b.Tag(arms ? "arms" : "no_arms");

  const float hd = f.half_depth;
  b.Add(BoxFromTo(-f.inner_half_width, f.inner_half_width, f.base_y,
                  f.seat_y - f.cushion_thickness + 0.002f, -hd, hd - f.back_thickness + 0.002f));
  b.Add(BoxFromTo(-f.half_width, f.half_width, f.base_y, f.back_top, hd - f.back_thickness, hd));
  if (f.base_y > 0.0f && !legs) {  // A recessed plinth.
    b.Add(BoxFromTo(-f.half_width + 0.03f, f.half_width - 0.03f, 0.0f, f.base_y + 0.002f,
                    -hd + 0.03f, hd - 0.03f));
  }
  AddSofaCushions(f, rng, &b);

  // The chaise of an L-shaped sofa extends the seat at one end towards the front (-Z).
  const float side = rng->Bernoulli(0.5) ? 1.0f : -1.0f;
  const float chaise = l_shaped ? Uniform(rng, 0.55, 0.8) : 0.0f;
  if (l_shaped) {
    const float x_in = side * (f.inner_half_width - f.cushion_width);
    const float x_out = side * f.inner_half_width;
    b.Add(BoxFromTo(x_in, x_out, f.base_y, f.seat_y - f.cushion_thickness + 0.002f, -hd - chaise,
                    -hd + 0.002f));
    b.Add(Slab({0.5f * f.cushion_width - 0.004f, 0.5f * chaise - 0.01f, 0.04f},
               f.seat_y - f.cushion_thickness, f.seat_y, kCornerSides, 0.03f, 0.5f * (x_in + x_out),
               -hd - 0.5f * chaise));
    b.Tag(side > 0 ? "chaise_right" : "chaise_left");
  }
  if (arms) {
    const bool rolled = rng->Bernoulli(0.4);
    const float roll = rolled ? 0.55f * arm_width : 0.0f;  // The roll sits on top of the arm.
    const float arm_top =
        std::max(f.seat_y + 0.08f, std::min(Uniform(rng, 0.55, 0.7), f.back_top - 0.1f - roll));
    const TriangleMesh arm = SofaArm(f, arm_top, rolled, -hd);
    // No arm on the chaise's end: its seat runs out into the open.
    if (!l_shaped || side < 0) b.Add(arm);
    if (!l_shaped || side > 0) b.Add(MirroredX(arm));
    b.Tag(rolled ? "rolled_arms" : "box_arms");
  }
  if (legs) {
    const LegStyle style = RandomLegStyle(rng, 0.03, 0.06, 0.0);
    const float lx = f.half_width - 0.05f, lz = hd - 0.05f;
    std::vector<Eigen::Vector2f> feet = {{-lx, -lz}, {lx, -lz}, {-lx, lz}, {lx, lz}};
    if (f.seats >= 3) {
      feet.emplace_back(0.0f, -lz);
      feet.emplace_back(0.0f, lz);
    }
    if (l_shaped) feet.push_back({side * (f.inner_half_width - 0.05f), -hd - chaise + 0.05f});
    for (const Eigen::Vector2f& p : feet) b.Add(Leg(p.x(), p.y(), f.base_y + 0.01f, style));
    b.Tag("legs");
  }
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Cabinets (02933112): panel carcasses with doors, drawer stacks, drawers over doors, two
// drawer columns or an open top over doors; plinths recessed at the front, legs or no base; top
// slabs with front overhang; bar, knob, edge-pull or no handles. Always asymmetric (the fronts).
namespace {

struct FrontStyle {
  float face_z, thickness, gap;
  Handle handle;
};

// `count` doors side by side, hinged at the outer edges so the handles meet in the middle.
void AddDoorRow(float x0, float x1, float y0, float y1, int count, const FrontStyle& s, Rng* rng,
                ModelBuilder* b) {
  const float step = (x1 - x0) / count;
  for (int i = 0; i < count; ++i) {
    const bool hinge_left = 2 * i + 1 == count ? rng->Bernoulli(0.5) : 2 * i < count;
    AddFront(DoorFront(x0 + i * step, x0 + (i + 1) * step, y0, y1, hinge_left), s.face_z,
             s.thickness, s.gap, s.handle, b);
  }
}

// `count` drawers stacked between y0 and y1; graduated stacks have deeper drawers at the bottom.
void AddDrawerStack(float x0, float x1, float y0, float y1, int count, bool graduated,
                    const FrontStyle& s, ModelBuilder* b) {
  std::vector<float> weights(count, 1.0f);
  if (graduated) {
    for (int i = 0; i < count; ++i) weights[i] = 1.0f + 0.35f * (count - 1 - i);
  }
  float total = 0.0f;
  for (float w : weights) total += w;
  float y = y0;
  for (int i = 0; i < count; ++i) {
    const float next = y + (y1 - y0) * weights[i] / total;
    AddFront(DrawerFront(x0, x1, y, next), s.face_z, s.thickness, s.gap, s.handle, b);
    y = next;
  }
}

int DoorCount(float width, Rng* rng) {
  if (width < 0.55f) return 1;
  if (width < 1.1f) return 2;
  return rng->UniformInt(3, 4);
}

GeneratedShape GenerateCabinet(Rng* rng) {
  ModelBuilder b("cabinet");
  const bool tall = rng->Bernoulli(0.3);
  const float width = Uniform(rng, 0.4, 1.6), depth = Uniform(rng, 0.35, 0.62);
  const float height = tall ? Uniform(rng, 1.2, 2.0) : Uniform(rng, 0.45, 0.95);
  const float hw = 0.5f * width, hd = 0.5f * depth;
  const int base = ChooseIndex(rng, {0.4, 0.25, 0.35});  // Plinth, legs, none.
  const float base_y = base == 2   ? 0.0f
                       : base == 0 ? Uniform(rng, 0.06, 0.14)
                                   : Uniform(rng, 0.08, 0.2);
  const bool top_slab = rng->Bernoulli(0.5);
  const float top_thickness = Uniform(rng, 0.02, 0.04);
  const float carcass_top = top_slab ? height - top_thickness : height;
  const float panel = Uniform(rng, 0.016, 0.022);
  const int layout = tall ? ChooseIndex(rng, {0.55, 0.2, 0.25, 0.0})
                          : ChooseIndex(rng, {0.35, 0.3, 0.2, width > 0.9f ? 0.15 : 0.0});
  const bool open_compartment = tall && layout == 2;
  if (open_compartment) {  // The open part shows the panels inside.
    AddCarcass(width, depth, base_y, carcass_top, panel, &b);
  } else {
    b.Add(BoxFromTo(-hw, hw, base_y, carcass_top, -hd, hd));
  }
  static const char* kBaseNames[] = {"plinth", "legs", "no_base"};
  b.Tag(tall ? "tall" : "low");
  b.Tag(kBaseNames[base]);
  if (base == 0) AddRecessedPlinth(width, depth, base_y, Uniform(rng, 0.04, 0.08), &b);
  if (base == 1) {
    const LegStyle style = RandomLegStyle(rng, 0.03, 0.05, 0.02);
    for (float sx : {-1.0f, 1.0f}) {
      for (float sz : {-1.0f, 1.0f}) {
        b.Add(Leg(sx * (hw - 0.04f), sz * (hd - 0.04f), base_y + 0.003f, style));
      }
    }
  }
  // Cabinets always have pulls: bars, knobs or edge pulls.
  const Handle handle = static_cast<Handle>(1 + ChooseIndex(rng, {0.55, 0.3, 0.15}));
  const FrontStyle s{-hd, Uniform(rng, 0.016, 0.024), Uniform(rng, 0.003, 0.007), handle};
  if (top_slab) {  // Overhangs the fronts and the sides, flush at the back.
    const float side = Uniform(rng, 0.0, 0.025), front = Uniform(rng, 0.0, 0.03);
    b.Add(BoxFromTo(-hw - side, hw + side, carcass_top - 0.001f, height, -hd - s.thickness - front,
                    hd));
    b.Tag("top_slab");
  }
  if (!tall && rng->Bernoulli(0.3)) {  // A splash board along the back of the top.
    b.Add(BoxFromTo(-hw, hw, height - 0.001f, height + Uniform(rng, 0.05, 0.12), hd - 0.02f, hd));
    b.Tag("upstand");
  }
  const float y0 = base_y, y1 = carcass_top;
  const int doors = DoorCount(width, rng);
  switch (layout) {
    case 0:  // Doors only.
      AddDoorRow(-hw, hw, y0, y1, doors, s, rng, &b);
      b.Tag(std::to_string(doors) + "_doors");
      break;
    case 1: {  // Drawers only, or doors over a bottom drawer when tall.
      if (tall) {
        const float split = y0 + Uniform(rng, 0.2, 0.35);
        AddDrawerStack(-hw, hw, y0, split, 1, false, s, &b);
        AddDoorRow(-hw, hw, split, y1, doors, s, rng, &b);
        b.Tag("doors_over_drawer");
      } else {
        const int count =
            std::clamp(static_cast<int>(std::round((y1 - y0) / Uniform(rng, 0.14, 0.3))), 2, 8);
        AddDrawerStack(-hw, hw, y0, y1, count, rng->Bernoulli(0.4), s, &b);
        b.Tag(std::to_string(count) + "_drawers");
      }
      break;
    }
    case 2: {
      if (tall) {  // An open shelf compartment over doors; its floor is a fixed shelf.
        const float split = y0 + (y1 - y0) * Uniform(rng, 0.45, 0.65);
        AddDoorRow(-hw, hw, y0, split, doors, s, rng, &b);
        b.Add(BoxFromTo(-hw + panel, hw - panel, split - 0.5f * panel, split + 0.5f * panel, -hd,
                        hd - panel));
        const float shelf = 0.5f * (split + y1);
        b.Add(BoxFromTo(-hw + panel, hw - panel, shelf - 0.5f * panel, shelf + 0.5f * panel,
                        -hd + 0.02f, hd - panel));
        b.Tag("open_over_doors");
      } else {  // A row of drawers over doors.
        const float split = y1 - Uniform(rng, 0.12, 0.2);
        AddDoorRow(-hw, hw, y0, split, doors, s, rng, &b);
        const float step = width / doors;
        for (int i = 0; i < doors; ++i) {
          AddFront(DrawerFront(-hw + i * step, -hw + (i + 1) * step, split, y1), s.face_z,
                   s.thickness, s.gap, s.handle, &b);
        }
        b.Tag("drawers_over_doors");
      }
      break;
    }
    case 3: {  // Two drawer columns (a chest).
      const int count = rng->UniformInt(2, 5);
      AddDrawerStack(-hw, 0.0f, y0, y1, count, false, s, &b);
      AddDrawerStack(0.0f, hw, y0, y1, count, false, s, &b);
      b.Tag("drawer_columns");
      break;
    }
  }
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Bookshelves (02871439): closed cases with a back panel (some on a plinth with a crown), open
// cases without a back (2-fold), open frames on four posts, cube grids and leaning ladder
// shelves; two to eight boards, vertical dividers.
namespace {

enum class ShelfKind { kClosed, kClosedPlinth, kOpen, kFrame, kCubes, kLadder };

// Boards at `count` heights between y0 and y1 (exclusive), across x in [-hx, hx].
void AddBoards(float hx, float z0, float z1, float y0, float y1, int count, float t, bool uneven,
               Rng* rng, ModelBuilder* b) {
  for (int i = 1; i <= count; ++i) {
    float y = y0 + (y1 - y0) * i / (count + 1);
    if (uneven) y += Uniform(rng, -0.25, 0.25) * (y1 - y0) / (count + 1);
    b->Add(BoxFromTo(-hx, hx, y - 0.5f * t, y + 0.5f * t, z0, z1));
  }
}

// `count` vertical dividers evenly spaced across [-hx, hx], placed as exact half-turn pairs
// (and one centred divider when the count is odd) so that they never break a 2-fold symmetry.
void AddDividers(float hx, float y0, float y1, float z0, float z1, int count, float t,
                 ModelBuilder* b) {
  for (int i = 1; 2 * i <= count; ++i) {
    const float x = hx - 2 * hx * i / (count + 1);
    const TriangleMesh divider = BoxFromTo(x - 0.5f * t, x + 0.5f * t, y0, y1, z0, z1);
    if (z0 == -z1) {
      b->AddWithHalfTurn(divider);
    } else {
      b->AddMirrored(divider);
    }
  }
  if (count % 2 == 1) b->Add(BoxFromTo(-0.5f * t, 0.5f * t, y0, y1, z0, z1));
}

void BuildLadderShelf(float width, float height, float depth, float t, Rng* rng, ModelBuilder* b) {
  // Two rails lean from the floor at the front against the wall at the back (+Z).
  const float hd = 0.5f * depth, hw = 0.5f * width;
  const float angle = std::atan2(depth, height), length = std::hypot(depth, height);
  const float rail = Uniform(rng, 0.025, 0.045);
  for (float sx : {-1.0f, 1.0f}) {
    b->Add(OrientedBox({sx * (hw - 0.5f * rail), 0.5f * height, 0.0f}, RotationX(angle),
                       {0.5f * rail, 0.5f * length, 0.5f * rail}));
  }
  const int boards = rng->UniformInt(3, 5);
  for (int i = 0; i < boards; ++i) {
    const float y = height * (0.12f + 0.72f * i / (boards - 1));
    const float rail_z = -hd + depth * y / height;  // Where the rails are at height y.
    b->Add(BoxFromTo(-hw + rail, hw - rail, y - 0.5f * t, y + 0.5f * t, rail_z - 0.02f, hd));
  }
  b->Tag(std::to_string(boards) + "_boards");
}

GeneratedShape GenerateBookshelf(Rng* rng) {
  ModelBuilder b("bookshelf");
  const ShelfKind kind =
      static_cast<ShelfKind>(ChooseIndex(rng, {0.5, 0.12, 0.1, 0.08, 0.14, 0.06}));
  const float width = Uniform(rng, 0.45, 1.4), height = Uniform(rng, 0.6, 2.1);
  const float depth = Uniform(rng, 0.22, 0.42), t = Uniform(rng, 0.015, 0.03);
  const float hw = 0.5f * width, hd = 0.5f * depth;
  static const char* kNames[] = {"closed", "closed_plinth", "open", "frame", "cubes", "ladder"};
  b.Tag(kNames[static_cast<int>(kind)]);
  if (kind == ShelfKind::kLadder) {
    BuildLadderShelf(width, height, depth, t, rng, &b);
    return b.Finish();
  }
  const int boards =
      std::clamp(static_cast<int>(std::round(height / Uniform(rng, 0.28, 0.4))) - 1, 1, 7);
  const bool uneven = rng->Bernoulli(0.3);
  const int dividers = width > 0.9f && rng->Bernoulli(0.5) ? rng->UniformInt(1, 2) : 0;
  switch (kind) {
    case ShelfKind::kClosed:
    case ShelfKind::kClosedPlinth: {
      const float plinth = kind == ShelfKind::kClosedPlinth ? Uniform(rng, 0.06, 0.12) : 0.0f;
      const float crown = kind == ShelfKind::kClosedPlinth ? Uniform(rng, 0.03, 0.06) : 0.0f;
      AddCarcass(width, depth, plinth, height - crown, t, &b);
      if (plinth > 0.0f) {
        AddRecessedPlinth(width, depth, plinth, Uniform(rng, 0.02, 0.05), &b);
        b.Add(
            BoxFromTo(-hw - 0.02f, hw + 0.02f, height - crown - 0.001f, height, -hd - 0.025f, hd));
      }
      AddBoards(hw - t, -hd + 0.01f, hd - t, plinth + t, height - crown - t, boards, t, uneven, rng,
                &b);
      AddDividers(hw - t, plinth + t, height - crown - t, -hd + 0.01f, hd - t, dividers, t, &b);
      break;
    }
    case ShelfKind::kOpen: {  // Sides, top and bottom, no back: everything centred in z.
      b.AddWithHalfTurn(BoxFromTo(hw - t, hw, 0.0f, height, -hd, hd));
      b.Add(BoxFromTo(-hw + t, hw - t, 0.0f, t, -hd, hd));
      b.Add(BoxFromTo(-hw + t, hw - t, height - t, height, -hd, hd));
      AddBoards(hw - t, -hd, hd, t, height - t, boards, t, uneven, rng, &b);
      AddDividers(hw - t, t, height - t, -hd, hd, dividers, t, &b);
      b.SetSymmetry(Symmetry::kRotate2);
      break;
    }
    case ShelfKind::kFrame: {  // Four corner posts carrying the boards.
      const float post = Uniform(rng, 0.02, 0.04);
      b.AddWithHalfTurn(BoxFromTo(hw - post, hw, 0.0f, height, hd - post, hd));
      b.AddWithHalfTurn(BoxFromTo(-hw, -hw + post, 0.0f, height, hd - post, hd));
      for (int i = 0; i <= boards; ++i) {  // From just above the floor to the very top.
        const float y = 0.08f + (height - 0.08f - 0.5f * t) * i / boards;
        b.Add(BoxFromTo(-hw + 0.001f, hw - 0.001f, y - 0.5f * t, y + 0.5f * t, -hd + 0.001f,
                        hd - 0.001f));
      }
      if (rng->Bernoulli(0.4)) {  // A back panel between the rear posts.
        b.Add(BoxFromTo(-hw + post, hw - post, 0.05f, height, hd - 0.012f, hd - 0.002f));
        b.Tag("back_panel");
      } else {
        b.SetSymmetry(Symmetry::kRotate2);
      }
      break;
    }
    case ShelfKind::kCubes: {  // A grid of equal cubbies.
      const int rows = std::clamp(static_cast<int>(std::round(height / 0.36f)), 1, 6);
      const int cols = std::clamp(static_cast<int>(std::round(width / 0.36f)), 1, 4);
      const bool back = rng->Bernoulli(0.7);
      if (back) {
        AddCarcass(width, depth, 0.0f, height, t, &b);
      } else {
        b.AddWithHalfTurn(BoxFromTo(hw - t, hw, 0.0f, height, -hd, hd));
        b.Add(BoxFromTo(-hw + t, hw - t, 0.0f, t, -hd, hd));
        b.Add(BoxFromTo(-hw + t, hw - t, height - t, height, -hd, hd));
        b.SetSymmetry(Symmetry::kRotate2);
      }
      const float z1 = back ? hd - t : hd;
      AddBoards(hw - t, -hd, z1, t, height - t, rows - 1, t, false, rng, &b);
      AddDividers(hw - t, t, height - t, -hd, z1, cols - 1, t, &b);
      b.Tag(back ? "back" : "no_back");
      b.Tag(std::to_string(rows) + "x" + std::to_string(cols));
      return b.Finish();
    }
    case ShelfKind::kLadder:
      break;
  }
  b.Tag(std::to_string(boards) + "_boards");
  if (dividers > 0) b.Tag(std::to_string(dividers) + "_dividers");
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Bathtubs (02808440): built-in tubs with an off-centre basin, a wall flange and a faucet deck
// (asymmetric); freestanding oval tubs with a rolled rim on claw feet or a plinth, either
// centred (2-fold) or with an off-centre basin and a floor-standing filler (asymmetric).
namespace {

void AddFaucet(float x, float rim_y, float toward_basin, ModelBuilder* b) {
  const Points spout = RoundedPath({{x, rim_y - 0.01f, 0.0f},
                                    {x, rim_y + 0.14f, 0.0f},
                                    {x + toward_basin * 0.12f, rim_y + 0.14f, 0.0f},
                                    {x + toward_basin * 0.14f, rim_y + 0.1f, 0.0f}},
                                   0.04f, 3);
  b->Add(Tube(spout, 0.012f, kRodSides));
  for (float z : {-0.09f, 0.09f}) b->Add(Cylinder({x, rim_y - 0.01f, z}, 0.018f, 0.07f, kRodSides));
}

GeneratedShape GenerateBathtub(Rng* rng) {
  ModelBuilder b("bathtub");
  const int kind = ChooseIndex(rng, {0.5, 0.24, 0.26});  // Built-in, centred, off-centre.
  const float hl = 0.5f * Uniform(rng, 1.4, 1.8), hw = 0.5f * Uniform(rng, 0.68, 0.85);
  const float height = Uniform(rng, 0.45, 0.62);
  const float end = rng->Bernoulli(0.5) ? 1.0f : -1.0f;  // The faucet's end.
  if (kind == 0) {
    b.Tag("built_in");
    const float side_rim = Uniform(rng, 0.06, 0.1);
    const float wide_rim = Uniform(rng, 0.14, 0.22), narrow_rim = Uniform(rng, 0.05, 0.08);
    ContainerSpec spec;
    spec.bottom = spec.top = {hl, hw, 0.01f};
    spec.height = height;
    spec.cavity_top = {hl - 0.5f * (wide_rim + narrow_rim), hw - side_rim,
                       Uniform(rng, 0.12, 0.25)};
    spec.cavity_bottom = spec.cavity_top.Inset(Uniform(rng, 0.06, 0.12));
    spec.floor_y = Uniform(rng, 0.08, 0.15);
    spec.cavity_offset_x = -end * 0.5f * (wide_rim - narrow_rim);
    b.Add(OpenContainer(spec, kCornerSides));
    // Tiled flanges along the alcove's walls (back and both ends) and an apron panel in front.
    const float flange = height + Uniform(rng, 0.03, 0.1);
    b.Add(BoxFromTo(-hl, hl, height - 0.001f, flange, hw - 0.03f, hw));
    b.AddMirrored(BoxFromTo(hl - 0.03f, hl, height - 0.001f, flange, -hw, hw - 0.029f));
    b.Add(BoxFromTo(-hl, hl, 0.0f, height - 0.015f, -hw - 0.025f, -hw + 0.002f));
    AddFaucet(end * (hl - 0.5f * wide_rim), height, -end, &b);
    return b.Finish();
  }
  const bool centred = kind == 1;
  b.Tag(centred ? "freestanding" : "freestanding_offset");
  const RoundedRect top{hl, hw, hw * Uniform(rng, 0.5, 0.95)};
  const float foot_height = rng->Bernoulli(0.5) ? Uniform(rng, 0.06, 0.14) : 0.0f;
  ContainerSpec spec;
  spec.top = top;
  spec.bottom = top.Inset(Uniform(rng, 0.04, 0.12));
  spec.height = height - foot_height;
  spec.lip = Uniform(rng, 0.01, 0.025);
  spec.lip_height = 0.03f;
  spec.cavity_top = top.Inset(Uniform(rng, 0.03, 0.05));
  spec.cavity_bottom = spec.cavity_top.Inset(Uniform(rng, 0.08, 0.15));
  spec.floor_y = Uniform(rng, 0.05, 0.12);
  spec.cavity_offset_x = centred ? 0.0f : end * Uniform(rng, 0.05, 0.1);
  TriangleMesh tub = OpenContainer(spec, kRoundSides);
  TransformPart(Eigen::Matrix3f::Identity(), {0.0f, foot_height, 0.0f}, &tub);
  b.Add(tub);
  if (foot_height > 0.0f) {  // Claw feet under the corners, as half-turn pairs.
    const float fx = spec.bottom.half_x - 0.12f, fz = spec.bottom.half_z - 0.08f;
    for (float sx : {-1.0f, 1.0f}) {
      b.AddWithHalfTurn(
          Lathe({{0.025f, 0.0f}, {0.045f, 0.5f * foot_height}, {0.03f, foot_height + 0.02f}},
                kRodSides, false, sx * fx, fz));
    }
    b.Tag("claw_feet");
  } else {
    b.Tag("plinth");
  }
  if (centred) {
    b.SetSymmetry(Symmetry::kRotate2);
  } else {  // A floor-standing filler at the far end of the off-centre basin.
    const float x = -end * (hl + 0.08f), y = height + 0.12f;
    b.Add(Tube(RoundedPath({{x, 0.0f, 0.0f},
                            {x, y, 0.0f},
                            {x + end * 0.25f, y, 0.0f},
                            {x + end * 0.27f, y - 0.05f, 0.0f}},
                           0.05f, 3),
               0.016f, kRodSides));
    b.Add(Cylinder({x, 0.0f, 0.0f}, 0.06f, 0.015f, kRoundSides));
  }
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Displays (03211117): monitors on a neck and foot, TVs on two feet or a pedestal, wall-mounted
// panels with a bracket, and deep CRT monitors; aspect ratios 16:9, 16:10, 4:3 and 21:9, with a
// back housing and tilt. Always asymmetric (front screen, back housing and stand).
namespace {

// The panel in its own frame: centred at the origin, screen facing -Z.
TriangleMesh DisplayPanel(float width, float height, float thickness, bool housing, Rng* rng) {
  TriangleMesh panel =
      PanelXY({0, 0, 0}, 0.5f * width, 0.5f * height, 0.006f, thickness, kCornerSides);
  const float bezel = Uniform(rng, 0.005, 0.025);
  panel.Append(BoxFromTo(-0.5f * width + bezel, 0.5f * width - bezel, -0.5f * height + bezel,
                         0.5f * height - bezel, -0.5f * thickness - 0.0015f,
                         -0.5f * thickness + 0.001f));
  if (housing) {
    const float hx = width * Uniform(rng, 0.25, 0.4), hy = height * Uniform(rng, 0.25, 0.4);
    panel.Append(BoxFromTo(-hx, hx, -hy, hy, 0.5f * thickness - 0.001f,
                           0.5f * thickness + Uniform(rng, 0.02, 0.07)));
  }
  return panel;
}

GeneratedShape GenerateDisplay(Rng* rng) {
  ModelBuilder b("display");
  const int kind = ChooseIndex(rng, {0.5, 0.15, 0.15, 0.12, 0.08});
  static const char* kNames[] = {"monitor", "tv_feet", "tv_pedestal", "wall_mounted", "crt"};
  b.Tag(kNames[kind]);
  const double aspects[] = {16.0 / 9.0, 16.0 / 10.0, 4.0 / 3.0, 21.0 / 9.0};
  const double aspect = kind == 4 ? 4.0 / 3.0 : aspects[ChooseIndex(rng, {0.6, 0.25, 0.1, 0.05})];
  const float diagonal = kind == 0   ? Uniform(rng, 0.45, 0.8)
                         : kind == 4 ? Uniform(rng, 0.35, 0.5)
                                     : Uniform(rng, 0.8, 1.5);
  const float width = static_cast<float>(diagonal * aspect / std::sqrt(1.0 + aspect * aspect));
  const float height = static_cast<float>(diagonal / std::sqrt(1.0 + aspect * aspect));
  if (kind == 4) {  // CRT: a bezel box and a tapered tube housing behind it, on a small foot.
    const float depth = Uniform(rng, 0.3, 0.45), y = 0.5f * height + 0.06f;
    b.Add(BoxFromTo(-0.5f * width, 0.5f * width, y - 0.5f * height, y + 0.5f * height, -0.03f,
                    0.03f));
    TriangleMesh tube = Loft({{{0.48f * width, 0.48f * height, 0.02f}, 0.0f},
                              {{0.3f * width, 0.28f * height, 0.03f}, depth}},
                             kCornerSides);
    // (x, y, z) -> (-x, z, y): the loft axis becomes +Z (backwards), the outline's z becomes y.
    Eigen::Matrix3f to_back;
    to_back << -1, 0, 0, 0, 0, 1, 0, 1, 0;
    TransformPart(to_back, {0.0f, y, 0.02f}, &tube);
    b.Add(tube);
    b.Add(BoxFromTo(-0.15f * width, 0.15f * width, 0.0f, y - 0.5f * height + 0.005f, -0.05f,
                    0.5f * depth));
    return b.Finish();
  }
  const bool tv = kind == 1 || kind == 2;
  const float thickness = kind == 0 ? Uniform(rng, 0.012, 0.03) : Uniform(rng, 0.025, 0.06);
  // TVs and wall panels always carry their electronics in a housing at the back.
  const bool housing = kind != 0 || rng->Bernoulli(0.7);
  TriangleMesh panel = DisplayPanel(width, height, thickness, housing, rng);
  const float back_z = 0.5f * thickness + (housing ? 0.02f : 0.0f);
  if (kind == 3) {  // Wall bracket behind the panel.
    panel.Append(BoxFromTo(-0.2f * width, 0.2f * width, -0.2f * height, 0.2f * height,
                           back_z - 0.01f, back_z + Uniform(rng, 0.03, 0.07)));
    TransformPart(Eigen::Matrix3f::Identity(), {0.0f, 0.5f * height, 0.0f}, &panel);
    b.Add(panel);
    return b.Finish();
  }
  const float lift = tv ? Uniform(rng, 0.04, 0.1) : Uniform(rng, 0.05, 0.15);
  const float center_y = lift + 0.5f * height;
  TransformPart(RotationX(Uniform(rng, -0.03, tv ? 0.03 : 0.15)), {0.0f, center_y, 0.0f}, &panel);
  b.Add(panel);
  if (kind == 1) {  // Two feet near the ends.
    // The feet reach further forward than backward, to keep the set from tipping over.
    const float x = 0.5f * width * Uniform(rng, 0.6, 0.85);
    const float front = Uniform(rng, 0.1, 0.18), back = Uniform(rng, 0.02, 0.06);
    for (float sx : {-1.0f, 1.0f}) {
      b.Add(BoxFromTo(sx * x - 0.02f, sx * x + 0.02f, 0.0f, 0.012f, -front, back));
      b.Add(BoxFromTo(sx * x - 0.012f, sx * x + 0.012f, 0.0f, lift + 0.06f, -0.01f, 0.01f));
    }
    return b.Finish();
  }
  // A neck behind the panel on a foot (rectangular, round or for TVs a wide plate).
  const float neck_z = back_z + 0.012f, neck_w = Uniform(rng, 0.02, 0.05);
  b.Add(BoxFromTo(-neck_w, neck_w, 0.01f, center_y + 0.05f, neck_z - 0.012f, neck_z + 0.012f));
  const float foot_z = neck_z - Uniform(rng, 0.0, 0.07);
  if (!tv && rng->Bernoulli(0.4)) {
    b.Add(Slab(RoundedRect::Circle(Uniform(rng, 0.09, 0.13)), 0.0f, 0.015f, kRoundSides, 0.004f,
               0.0f, foot_z));
    b.Tag("round_foot");
  } else {
    const float fx = tv ? 0.5f * width * Uniform(rng, 0.3, 0.45) : Uniform(rng, 0.09, 0.14);
    const float fz = Uniform(rng, 0.07, 0.12);
    b.Add(Slab({fx, fz, 0.01f}, 0.0f, 0.015f, kCornerSides, 0.004f, 0.0f, foot_z));
    b.Tag("plate_foot");
  }
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Containers shared by trash bins and boxes/baskets: round, rectangular or square, tapered,
// open or lidded, with side handles, or with a hinged lid standing open (asymmetric).
namespace {

// Oval: a stadium (a rectangle with fully rounded ends), 2-fold and clearly not 4-fold.
enum class ContainerShape { kRound, kRect, kSquare, kOval };
constexpr const char* kContainerShapeNames[] = {"round", "rectangular", "square", "oval"};

struct ContainerModel {
  ContainerShape shape;
  float height, half_x, half_z, taper, wall;
  float lip = 0.0f;
};

RoundedRect ContainerTopOutline(const ContainerModel& c, float corner_radius) {
  if (c.shape == ContainerShape::kRound) return RoundedRect::Circle(c.half_x);
  if (c.shape == ContainerShape::kOval) return {c.half_x, c.half_z, c.half_z};
  return {c.half_x, c.half_z, std::min(corner_radius, 0.9f * std::min(c.half_x, c.half_z))};
}

int ContainerSides(const ContainerModel& c) {
  switch (c.shape) {
    case ContainerShape::kRound:
      return kSmoothSides;
    case ContainerShape::kOval:
      return kRoundSides;
    default:
      return kCornerSides;
  }
}

// The container body; returns the top outline (without lip).
RoundedRect AddContainerBody(const ContainerModel& c, float corner_radius, Rng* rng,
                             ModelBuilder* b) {
  const RoundedRect top = ContainerTopOutline(c, corner_radius);
  ContainerSpec spec = ThinWalledContainer(top.Scaled(c.taper), top, c.height, c.wall,
                                           std::max(0.008f, 2.0f * c.wall));
  if (c.lip > 0.0f) {
    spec.lip = c.lip;
    spec.lip_height = Uniform(rng, 0.01, 0.03);
  }
  b->Add(OpenContainer(spec, ContainerSides(c)));
  return top;
}

// A flat or domed lid sitting on the rim (rotation-symmetric whenever the body is).
void AddContainerLid(const ContainerModel& c, const RoundedRect& top, Rng* rng, ModelBuilder* b) {
  const RoundedRect lid = top.Inset(-(c.lip + 0.003f));
  const float thickness = Uniform(rng, 0.01, 0.025);
  const bool dome = c.shape == ContainerShape::kRound && rng->Bernoulli(0.5);
  if (dome) {
    const float r = lid.half_x, rise = r * Uniform(rng, 0.2, 0.5);
    std::vector<std::pair<float, float>> profile = {{r, c.height}};
    for (int i = 0; i <= 4; ++i) {
      const float a = 0.5f * kPi * i / 5.0f;
      profile.push_back({r * std::cos(a), c.height + thickness + rise * std::sin(a)});
    }
    b->Add(Lathe(profile, kSmoothSides));
    b->Tag("dome_lid");
  } else {
    b->Add(Slab(lid, c.height - 0.002f, c.height + thickness, ContainerSides(c), 0.3f * thickness));
    b->Tag("flat_lid");
  }
}

// Two handles at +-X (one and its exact half turn), just outside the wall at 80% of the height.
TriangleMesh SideHandlePair(const ContainerModel& c) {
  const float y = 0.8f * c.height;
  const float wall_x = c.half_x * (c.taper + (1.0f - c.taper) * 0.8f) - 0.004f;
  const float span = std::min(0.1f, 0.6f * c.half_z), out = 0.045f;
  const Points corners = {
      {wall_x, y, -span}, {wall_x + out, y, -span}, {wall_x + out, y, span}, {wall_x, y, span}};
  TriangleMesh pair = Tube(RoundedPath(corners, 0.015f, 3), 0.012f, kRodSides);
  pair.Append(RotatedY180(pair));
  return pair;
}

// A lid hinged at the back (+Z) standing open, and a foot pedal at the front.
void AddOpenLidAndPedal(const ContainerModel& c, const RoundedRect& top, bool pedal, Rng* rng,
                        ModelBuilder* b) {
  const RoundedRect lid_outline = top.Inset(-(c.lip + 0.003f));
  const float thickness = Uniform(rng, 0.01, 0.02);
  TriangleMesh lid =
      Slab(lid_outline, 0.0f, thickness, ContainerSides(c), 0.0f, 0.0f, -lid_outline.half_z);
  // Rotating about X by a positive angle lifts the front edge (z < 0) up.
  TransformPart(RotationX(Uniform(rng, 0.5, 1.45)), {0.0f, c.height, lid_outline.half_z}, &lid);
  b->Add(lid);
  b->Add(BoxFromTo(-0.3f * c.half_x, 0.3f * c.half_x, c.height - 0.03f, c.height + 0.01f,
                   c.half_z - 0.005f, c.half_z + 0.02f));
  b->Tag("open_lid");
  if (pedal) {
    const float z = -c.half_z * c.taper;
    b->Add(BoxFromTo(-0.06f, 0.06f, 0.01f, 0.035f, z - 0.07f, z + 0.01f));
    b->Tag("pedal");
  }
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Trash bins (02747177) and boxes / baskets ("box", synset 02801938 basket) are containers of a
// shape with a feature; each kind states the symmetry that its shape and feature guarantee.
// Real bins are mostly 2-fold (rectangular), often rotation-invariant (round), rarely asymmetric
// (an open hinged lid) or 4-fold (square); real baskets are lower and wider, mostly 2-fold.
namespace {

enum class ContainerFeature {
  kOpen,
  kLid,
  kSideHandles,
  kFourHandles,
  kArchHandle,
  kOpenLid,
  kOpenLidAndPedal
};

struct ContainerKind {
  ContainerShape shape;
  ContainerFeature feature;
  Symmetry symmetry;
  double weight;
};

// Size ranges of a container category (metres).
struct ContainerRanges {
  double min_height, max_height, min_half_x, max_half_x;
  double min_taper, min_wall, max_wall, lip_probability, max_lip, max_corner;
};

void AddContainerFeature(const ContainerModel& c, const RoundedRect& top, ContainerFeature feature,
                         Rng* rng, ModelBuilder* b) {
  switch (feature) {
    case ContainerFeature::kOpen:
      b->Tag("open");
      return;
    case ContainerFeature::kLid:
      AddContainerLid(c, top, rng, b);
      return;
    case ContainerFeature::kSideHandles:
      b->Add(SideHandlePair(c));
      b->Tag("side_handles");
      return;
    case ContainerFeature::kFourHandles: {  // The +-X pair and its quarter turn.
      const TriangleMesh pair = SideHandlePair(c);
      b->Add(pair);
      b->Add(RotatedY90(pair));
      b->Tag("four_handles");
      return;
    }
    case ContainerFeature::kArchHandle: {  // From -X over the top to +X: a half and its turn.
      const float r = c.half_x - 0.5f * c.wall, rise = Uniform(rng, 0.12, 0.25);
      Points half_arch;
      for (int i = 0; i <= 6; ++i) {
        const float a = 0.5f * kPi * i / 6.0f;
        half_arch.emplace_back(r * std::sin(a), c.height - 0.03f + rise * std::cos(a), 0.0f);
      }
      b->AddWithHalfTurn(Tube(half_arch, 0.012f, kRodSides));
      b->Tag("arch_handle");
      return;
    }
    case ContainerFeature::kOpenLid:
    case ContainerFeature::kOpenLidAndPedal:
      AddOpenLidAndPedal(c, top, feature == ContainerFeature::kOpenLidAndPedal, rng, b);
      return;
  }
}

GeneratedShape GenerateContainer(const std::string& category,
                                 const std::vector<ContainerKind>& kinds, const ContainerRanges& r,
                                 Rng* rng) {
  ModelBuilder b(category);
  std::vector<double> weights;
  for (const ContainerKind& kind : kinds) weights.push_back(kind.weight);
  const ContainerKind& kind = kinds[ChooseWeighted(rng, weights)];
  ContainerModel c;
  c.shape = kind.shape;
  c.height = Uniform(rng, r.min_height, r.max_height);
  c.half_x = Uniform(rng, r.min_half_x, r.max_half_x);
  const bool elongated = c.shape == ContainerShape::kRect || c.shape == ContainerShape::kOval;
  c.half_z = elongated ? c.half_x * Uniform(rng, 0.55, 0.8) : c.half_x;
  c.taper = rng->Bernoulli(0.6) ? Uniform(rng, r.min_taper, 0.95) : 1.0f;
  c.wall = Uniform(rng, r.min_wall, r.max_wall);
  c.lip = rng->Bernoulli(r.lip_probability) ? Uniform(rng, 0.004, r.max_lip) : 0.0f;
  b.Tag(kContainerShapeNames[static_cast<int>(c.shape)]);
  if (c.taper < 1.0f) b.Tag("tapered");
  const RoundedRect top = AddContainerBody(c, Uniform(rng, 0.01, r.max_corner), rng, &b);
  AddContainerFeature(c, top, kind.feature, rng, &b);
  b.SetSymmetry(kind.symmetry);
  return b.Finish();
}

GeneratedShape GenerateTrashBin(Rng* rng) {
  using S = ContainerShape;
  using F = ContainerFeature;
  static const std::vector<ContainerKind> kinds = {
      {S::kRound, F::kOpen, Symmetry::kRotateInf, 0.14},
      {S::kRound, F::kLid, Symmetry::kRotateInf, 0.06},
      {S::kOval, F::kOpen, Symmetry::kRotate2, 0.08},
      {S::kRect, F::kOpen, Symmetry::kRotate2, 0.32},
      {S::kRect, F::kLid, Symmetry::kRotate2, 0.12},
      {S::kRect, F::kSideHandles, Symmetry::kRotate2, 0.1},
      {S::kSquare, F::kOpen, Symmetry::kRotate4, 0.04},
      {S::kRound, F::kOpenLidAndPedal, Symmetry::kNone, 0.07},
      {S::kRect, F::kOpenLidAndPedal, Symmetry::kNone, 0.07},
  };
  return GenerateContainer("trashbin", kinds,
                           {0.3, 0.75, 0.12, 0.24, 0.72, 0.004, 0.01, 0.5, 0.012, 0.06}, rng);
}

GeneratedShape GenerateBox(Rng* rng) {
  using S = ContainerShape;
  using F = ContainerFeature;
  static const std::vector<ContainerKind> kinds = {
      {S::kRect, F::kOpen, Symmetry::kRotate2, 0.35},
      {S::kRect, F::kSideHandles, Symmetry::kRotate2, 0.14},
      {S::kRect, F::kLid, Symmetry::kRotate2, 0.1},
      {S::kSquare, F::kOpen, Symmetry::kRotate4, 0.08},
      {S::kSquare, F::kFourHandles, Symmetry::kRotate4, 0.06},
      {S::kRound, F::kOpen, Symmetry::kRotateInf, 0.08},
      {S::kOval, F::kArchHandle, Symmetry::kRotate2, 0.08},
      {S::kRect, F::kOpenLid, Symmetry::kNone, 0.11},
  };
  return GenerateContainer("box", kinds,
                           {0.15, 0.4, 0.15, 0.3, 0.75, 0.005, 0.012, 0.4, 0.01, 0.05}, rng);
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Beds (02818832): single, double and king sizes; platform or legged frames; solid, padded or
// slatted headboards (or none), optional footboards, pillows at the head (+Z) and blankets
// towards the foot. A plain mattress on a base is 2-fold; everything else is asymmetric.
namespace {

TriangleMesh Headboard(float half_width, float height, float z0, float thickness, int style,
                       Rng* rng) {
  switch (style) {
    case 0:
      return BoxFromTo(-half_width, half_width, 0.0f, height, z0, z0 + thickness);
    case 1:
      return PanelXY({0.0f, 0.5f * height, z0 + 0.5f * thickness}, half_width, 0.5f * height,
                     Uniform(rng, 0.02, 0.15), thickness, kCornerSides, 0.3f * thickness);
    default: {
      TriangleMesh slatted;
      const float post = 0.05f;
      for (float sx : {-1.0f, 1.0f}) {
        slatted.Append(
            BoxFromTo(sx * half_width, sx * (half_width - post), 0.0f, height, z0, z0 + thickness));
      }
      slatted.Append(BoxFromTo(-half_width + post, half_width - post, height - 0.08f,
                               height - 0.01f, z0, z0 + thickness));
      const int slats = static_cast<int>(2 * half_width / 0.15f);
      for (int i = 1; i < slats; ++i) {
        const float x = -half_width + 2 * half_width * i / slats;
        slatted.Append(BoxFromTo(x - 0.02f, x + 0.02f, 0.25f, height - 0.05f, z0 + 0.2f * thickness,
                                 z0 + 0.8f * thickness));
      }
      return slatted;
    }
  }
}

GeneratedShape GenerateBed(Rng* rng) {
  ModelBuilder b("bed");
  const int size = ChooseIndex(rng, {0.35, 0.45, 0.2});
  const float width = size == 0   ? Uniform(rng, 0.9, 1.05)
                      : size == 1 ? Uniform(rng, 1.35, 1.65)
                                  : Uniform(rng, 1.8, 2.0);
  const float hw = 0.5f * width, hl = 0.5f * Uniform(rng, 1.95, 2.2);
  static const char* kSizes[] = {"single", "double", "king"};
  b.Tag(kSizes[size]);
  const bool platform = rng->Bernoulli(0.45);
  const float base_top = Uniform(rng, 0.25, 0.42);
  if (platform) {
    b.Add(BoxFromTo(-hw, hw, 0.0f, base_top, -hl, hl));
    b.Tag("platform");
  } else {
    const float leg = base_top - Uniform(rng, 0.1, 0.2);
    b.Add(BoxFromTo(-hw, hw, leg, base_top, -hl, hl));
    const LegStyle style = RandomLegStyle(rng, 0.05, 0.08, 0.0);
    b.AddWithHalfTurn(Leg(hw - 0.05f, hl - 0.05f, leg + 0.01f, style));
    b.AddWithHalfTurn(Leg(-(hw - 0.05f), hl - 0.05f, leg + 0.01f, style));
    b.Tag("legs");
  }
  const float mattress_top = base_top + Uniform(rng, 0.18, 0.3);
  b.Add(
      Slab({hw - 0.02f, hl - 0.02f, 0.05f}, base_top - 0.005f, mattress_top, kCornerSides, 0.04f));

  // A bed without a headboard is a plain mattress on its base (2-fold); only single and double
  // beds, because a king-size mattress is nearly square.
  const bool headboard = size == 2 || rng->Bernoulli(0.95);
  const bool plain = !headboard;
  if (headboard) {
    const int style = ChooseIndex(rng, {0.4, 0.4, 0.2});
    const float thickness = Uniform(rng, 0.04, 0.1);
    const float half = hw + Uniform(rng, 0.0, 0.04), head_height = Uniform(rng, 0.95, 1.3);
    b.Add(Headboard(half, head_height, hl - 0.001f, thickness, style, rng));
    static const char* kStyles[] = {"panel_headboard", "padded_headboard", "slatted_headboard"};
    b.Tag(kStyles[style]);
    if (rng->Bernoulli(0.25)) {  // Clearly lower than the headboard.
      const float foot_height = Uniform(rng, 0.4, std::min(0.65f, head_height - 0.35f));
      b.Add(Headboard(half, foot_height, -hl - thickness + 0.001f, thickness,
                      style == 2 ? 0 : style, rng));
      b.Tag("footboard");
    }
  } else {
    b.Tag("no_headboard");
  }
  if (plain) {
    b.SetSymmetry(Symmetry::kRotate2);
    return b.Finish();
  }
  if (rng->Bernoulli(0.85)) {  // Pillows at the head end.
    const int count = width > 1.2f ? 2 : 1;
    const float px = (width - 0.12f) / count, pz = Uniform(rng, 0.3, 0.42);
    const float thickness = Uniform(rng, 0.1, 0.16);
    for (int i = 0; i < count; ++i) {
      b.Add(Slab({0.5f * px - 0.02f, 0.5f * pz, 0.06f}, mattress_top - 0.01f,
                 mattress_top + thickness, kCornerSides, 0.45f * thickness,
                 -hw + 0.06f + (i + 0.5f) * px, hl - 0.06f - 0.5f * pz));
    }
    b.Tag(std::to_string(count) + "_pillows");
  }
  if (rng->Bernoulli(0.5)) {  // A blanket from the foot end, draping over the sides.
    const float end = hl * Uniform(rng, 0.1, 0.5), drape = Uniform(rng, 0.12, 0.25);
    const float top = mattress_top + 0.02f;
    b.Add(BoxFromTo(-hw - 0.03f, hw + 0.03f, top - 0.025f, top, -hl - 0.03f, end));
    b.AddMirrored(BoxFromTo(hw + 0.01f, hw + 0.03f, top - drape, top - 0.01f, -hl - 0.03f, end));
    b.Add(BoxFromTo(-hw - 0.03f, hw + 0.03f, top - drape, top - 0.01f, -hl - 0.03f, -hl - 0.01f));
    b.Tag("blanket");
  }
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// File cabinets (03337140): vertical files, lateral files and mobile pedestals on casters,
// drawer fronts with bar, edge or recessed pulls and label holders.
namespace {

GeneratedShape GenerateFileCabinet(Rng* rng) {
  ModelBuilder b("file_cabinet");
  const int kind = ChooseIndex(rng, {0.55, 0.25, 0.2});
  static const char* kNames[] = {"vertical", "lateral", "mobile_pedestal"};
  b.Tag(kNames[kind]);
  const float width = kind == 1 ? Uniform(rng, 0.75, 1.05) : Uniform(rng, 0.38, 0.5);
  const float depth = kind == 0   ? Uniform(rng, 0.45, 0.72)
                      : kind == 1 ? Uniform(rng, 0.4, 0.5)
                                  : Uniform(rng, 0.5, 0.6);
  const float height = kind == 2 ? Uniform(rng, 0.55, 0.65) : Uniform(rng, 0.5, 1.35);
  const float hw = 0.5f * width, hd = 0.5f * depth;
  const float base = kind == 2 ? 0.06f : Uniform(rng, 0.04, 0.08);
  b.Add(BoxFromTo(-hw, hw, base, height, -hd, hd));
  if (kind == 2) {  // Casters.
    for (float sx : {-1.0f, 1.0f}) {
      for (float sz : {-1.0f, 1.0f}) {
        const Vector3f wheel(sx * (hw - 0.05f), 0.025f, sz * (hd - 0.05f));
        b.Add(Rod(wheel - Vector3f(0.01f, 0, 0), wheel + Vector3f(0.01f, 0, 0), 0.025f, kRodSides));
        b.Add(BoxFromTo(wheel.x() - 0.015f, wheel.x() + 0.015f, 0.03f, base + 0.002f,
                        wheel.z() - 0.015f, wheel.z() + 0.015f));
      }
    }
  } else {
    AddRecessedPlinth(width, depth, base, Uniform(rng, 0.03, 0.05), &b);
  }
  const int drawers =
      kind == 2
          ? 3
          : std::clamp(static_cast<int>(std::round((height - base) / Uniform(rng, 0.28, 0.36))), 2,
                       5);
  const Handle handle = rng->Bernoulli(0.7) ? Handle::kBar : Handle::kEdgePull;
  const float thickness = Uniform(rng, 0.012, 0.02), gap = Uniform(rng, 0.004, 0.008);
  const bool labels = rng->Bernoulli(0.6);
  // A mobile pedestal has a shallow pencil drawer on top.
  const float pencil = kind == 2 ? 0.1f : 0.0f;
  const float step = (height - base - pencil) / drawers;
  for (int i = 0; i <= drawers; ++i) {
    const float y0 = base + i * step;
    const float y1 = i == drawers ? height : y0 + step;
    if (y1 - y0 < 0.01f) continue;
    const Front front = DrawerFront(-hw, hw, y0, y1);
    AddFront(front, -hd, thickness, gap, handle, &b);
    if (labels && y1 - y0 > 0.2f) {
      b.Add(BoxFromTo(front.handle_x - 0.045f, front.handle_x + 0.045f, front.handle_y + 0.03f,
                      front.handle_y + 0.06f, -hd - thickness - 0.004f, -hd - thickness + 0.001f));
    }
  }
  b.Tag(std::to_string(drawers) + "_drawers");
  if (labels) b.Tag("labels");
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Lamps (03636649): round table and floor lamps (rotation-invariant), square (4-fold) and
// rectangular (2-fold) shades on matching bases, and desk lamps with a jointed arm (asymmetric).
namespace {

GeneratedShape GenerateLamp(Rng* rng) {
  ModelBuilder b("lamp");
  const int kind = ChooseIndex(rng, {0.45, 0.2, 0.12, 0.13, 0.1});
  static const char* kNames[] = {"table", "floor", "square", "rectangular", "desk_arm"};
  b.Tag(kNames[kind]);
  if (kind == 4) {
    const float base_r = Uniform(rng, 0.07, 0.11);
    b.Add(Slab(RoundedRect::Circle(base_r), 0.0f, Uniform(rng, 0.015, 0.03), kRoundSides, 0.005f));
    const float elbow_y = Uniform(rng, 0.3, 0.45), reach = Uniform(rng, 0.25, 0.4);
    const Vector3f foot(0.0f, 0.02f, 0.03f), elbow(0.0f, elbow_y, 0.12f);
    const Vector3f head(0.0f, elbow_y + Uniform(rng, -0.05, 0.1), 0.12f - reach);
    b.Add(Tube({foot, elbow, head}, 0.008f, kRodSides));
    // The head: a shade opening downwards, tilted to face down and forward (-Z).
    const float r = Uniform(rng, 0.05, 0.08);
    TriangleMesh shade = ShadeShell(RoundedRect::Circle(r), RoundedRect::Circle(0.35f * r), -0.1f,
                                    0.0f, 0.003f, kRoundSides);
    TransformPart(RotationX(-Uniform(rng, 0.2, 0.6)), head, &shade);
    b.Add(shade);
    return b.Finish();
  }
  const bool round = kind <= 1;
  const float height = kind == 1 ? Uniform(rng, 1.3, 1.8) : Uniform(rng, 0.35, 0.7);
  const float shade_h = kind == 1 ? Uniform(rng, 0.2, 0.35) : Uniform(rng, 0.15, 0.3);
  const float shade_r = kind == 1 ? Uniform(rng, 0.15, 0.25) : Uniform(rng, 0.11, 0.22);
  const float aspect = kind == 3 ? Uniform(rng, 0.55, 0.8) : 1.0f;
  const float top_scale = Uniform(rng, 0.55, 1.0);
  const int sides = round ? kSmoothSides : kCornerSides;
  const RoundedRect shade_bottom =
      round ? RoundedRect::Circle(shade_r) : RoundedRect{shade_r, shade_r * aspect, 0.01f};
  const float shade_y = height - shade_h;
  b.Add(ShadeShell(shade_bottom, shade_bottom.Scaled(top_scale), shade_y, height, 0.004f, sides));
  // Base: a disc or a vase-like body for round lamps, a block for square and rectangular ones.
  const float base_r = round ? shade_r * Uniform(rng, 0.4, 0.75) : shade_r * Uniform(rng, 0.4, 0.6);
  float stem_bottom = 0.0f;
  if (round && kind == 0 && rng->Bernoulli(0.5)) {
    const float body_h = Uniform(rng, 0.4, 0.8) * shade_y;
    std::vector<std::pair<float, float>> profile;
    for (int i = 0; i <= 6; ++i) {
      const float t = i / 6.0f;
      profile.push_back(
          {base_r * (0.55f + 0.45f * std::sin(kPi * (0.15f + 0.85f * t))), body_h * t});
    }
    b.Add(Lathe(profile, kSmoothSides));
    stem_bottom = body_h - 0.01f;
    b.Tag("vase_base");
  } else {
    const float base_t = Uniform(rng, 0.02, 0.05);
    const RoundedRect base =
        round ? RoundedRect::Circle(base_r) : RoundedRect{base_r, base_r * aspect, 0.005f};
    b.Add(Slab(base, 0.0f, base_t, sides, 0.3f * base_t));
    stem_bottom = base_t - 0.002f;
  }
  const float stem_r = Uniform(rng, 0.008, 0.02);
  b.Add(Cylinder({0.0f, stem_bottom, 0.0f}, stem_r, shade_y + 0.6f * shade_h - stem_bottom,
                 kRoundSides));
  b.Add(Sphere({0.0f, shade_y + 0.6f * shade_h + 0.03f, 0.0f}, 0.035f, kRoundSides));
  b.SetSymmetry(round ? Symmetry::kRotateInf : kind == 2 ? Symmetry::kRotate4 : Symmetry::kRotate2);
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Bags (02773838): backpacks with straps at the back and a front pocket, messenger bags with a
// front flap and a shoulder strap, totes with a front pocket. Always asymmetric.
namespace {

GeneratedShape GenerateBag(Rng* rng) {
  ModelBuilder b("bag");
  const int kind = ChooseIndex(rng, {0.6, 0.25, 0.15});
  static const char* kNames[] = {"backpack", "messenger", "tote"};
  b.Tag(kNames[kind]);
  if (kind == 0) {
    const float hw = 0.5f * Uniform(rng, 0.26, 0.36), height = Uniform(rng, 0.38, 0.52);
    const float hd = 0.5f * Uniform(rng, 0.14, 0.24);
    const RoundedRect body{hw, hd, 0.6f * hd};
    b.Add(Loft({{body.Inset(0.02f), 0.0f},
                {body, 0.03f},
                {body.Scaled(0.96f), 0.75f * height},
                {body.Inset(0.3f * hd), 0.93f * height},
                {body.Inset(0.55f * hd), height}},
               kCornerSides));
    const float pocket_d = Uniform(rng, 0.04, 0.08);
    b.Add(Slab({0.75f * hw, 0.5f * pocket_d + 0.01f, 0.02f}, 0.03f,
               Uniform(rng, 0.4, 0.55) * height, kCornerSides, 0.015f, 0.0f,
               -hd - 0.5f * pocket_d + 0.01f));
    const float sx = Uniform(rng, 0.05, 0.09);
    for (float side : {-1.0f, 1.0f}) {
      const float x = side * sx;
      b.Add(Tube(RoundedPath({{x, 0.85f * height, hd - 0.01f},
                              {x, 0.7f * height, hd + 0.05f},
                              {x, 0.25f * height, hd + 0.05f},
                              {x, 0.05f * height, hd - 0.01f}},
                             0.06f, 3),
                 0.012f, kRodSides));
    }
    b.Add(Tube(RoundedPath({{-0.04f, height - 0.02f, 0.2f * hd},
                            {-0.04f, height + 0.04f, 0.2f * hd},
                            {0.04f, height + 0.04f, 0.2f * hd},
                            {0.04f, height - 0.02f, 0.2f * hd}},
                           0.02f, 3),
               0.007f, kRodSides));
    return b.Finish();
  }
  if (kind == 1) {
    const float hw = 0.5f * Uniform(rng, 0.32, 0.45), height = Uniform(rng, 0.25, 0.35);
    const float hd = 0.5f * Uniform(rng, 0.08, 0.14);
    b.Add(Slab({hw, hd, 0.03f}, 0.0f, height, kCornerSides, 0.015f));
    // The flap covers the top and hangs down over the front.
    const float flap_bottom = height * Uniform(rng, 0.3, 0.55);
    b.Add(BoxFromTo(-hw - 0.005f, hw + 0.005f, height - 0.002f, height + 0.008f, -hd - 0.01f, hd));
    b.Add(BoxFromTo(-hw - 0.005f, hw + 0.005f, flap_bottom, height + 0.008f, -hd - 0.012f,
                    -hd + 0.002f));
    for (float side : {-1.0f, 1.0f}) {
      const float x = side * 0.5f * hw;
      b.Add(BoxFromTo(x - 0.02f, x + 0.02f, flap_bottom - 0.03f, flap_bottom + 0.04f, -hd - 0.02f,
                      -hd - 0.008f));
    }
    const float rise = Uniform(rng, 0.25, 0.45);
    Points strap;
    for (int i = 0; i <= 8; ++i) {
      const float a = kPi * i / 8.0f;
      strap.emplace_back(-hw * std::cos(a), 0.7f * height + rise * std::sin(a), 0.0f);
    }
    b.Add(Tube(strap, 0.01f, kRodSides));
    return b.Finish();
  }
  const float hw = 0.5f * Uniform(rng, 0.3, 0.42), height = Uniform(rng, 0.3, 0.42);
  const float hd = 0.5f * Uniform(rng, 0.1, 0.18);
  ContainerSpec spec =
      ThinWalledContainer({0.85f * hw, hd, 0.02f}, {hw, 0.8f * hd, 0.02f}, height, 0.004f, 0.01f);
  b.Add(OpenContainer(spec, kCornerSides));
  for (float z : {-0.8f * hd, 0.8f * hd}) {
    Points handle;
    for (int i = 0; i <= 6; ++i) {
      const float a = kPi * i / 6.0f;
      handle.emplace_back(-0.45f * hw * std::cos(a), height - 0.02f + 0.18f * std::sin(a), z);
    }
    b.Add(Tube(handle, 0.008f, kRodSides));
  }
  b.Add(BoxFromTo(-0.6f * hw, 0.6f * hw, 0.05f, 0.55f * height, -hd - 0.02f, -0.85f * hd));
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Printers (04004475): laser printers with a paper cassette and a raised output bay, inkjets
// with a rear paper support and a front output tray, and multifunction printers with a scanner,
// a document feeder and a tilted control panel.
namespace {

GeneratedShape GeneratePrinter(Rng* rng) {
  ModelBuilder b("printer");
  const int kind = ChooseIndex(rng, {0.4, 0.35, 0.25});
  static const char* kNames[] = {"laser", "inkjet", "multifunction"};
  b.Tag(kNames[kind]);
  const float hw = 0.5f * Uniform(rng, 0.38, 0.55), hd = 0.5f * Uniform(rng, 0.32, 0.5);
  const float height = kind == 0   ? Uniform(rng, 0.22, 0.38)
                       : kind == 1 ? Uniform(rng, 0.14, 0.22)
                                   : Uniform(rng, 0.35, 0.5);
  b.Add(Slab({hw, hd, Uniform(rng, 0.005, 0.04)}, 0.0f, height, kCornerSides, 0.008f));
  // Control panel at the front right, tilted up towards the user.
  TriangleMesh panel = BoxFromTo(-0.08f, 0.08f, -0.01f, 0.012f, -0.05f, 0.05f);
  TransformPart(RotationX(-0.4f), {0.55f * hw, height, -hd + 0.03f}, &panel);
  b.Add(panel);
  if (kind == 0) {
    b.Add(BoxFromTo(-hw + 0.01f, hw - 0.01f, 0.01f, Uniform(rng, 0.07, 0.11), -hd - 0.012f,
                    -hd + 0.01f));
    const float bay = Uniform(rng, 0.03, 0.06);
    b.Add(BoxFromTo(-hw + 0.02f, hw - 0.02f, height - 0.01f, height + bay, hd * 0.1f, hd - 0.01f));
    TriangleMesh tray = BoxFromTo(-0.6f * hw, 0.6f * hw, 0.0f, 0.006f, -0.5f * hd, 0.0f);
    TransformPart(RotationX(0.15f), {0.0f, height + 0.003f, 0.1f * hd}, &tray);
    b.Add(tray);
  } else if (kind == 1) {
    // Paper support rising at the back, output tray sticking out at the front.
    TriangleMesh support =
        BoxFromTo(-0.8f * hw, 0.8f * hw, 0.0f, Uniform(rng, 0.15, 0.25), -0.003f, 0.003f);
    TransformPart(RotationX(Uniform(rng, 0.2, 0.45)), {0.0f, height - 0.01f, hd - 0.03f}, &support);
    b.Add(support);
    b.Add(
        BoxFromTo(-0.7f * hw, 0.7f * hw, 0.04f, 0.05f, -hd - Uniform(rng, 0.08, 0.2), -hd + 0.01f));
  } else {
    const float lid = Uniform(rng, 0.02, 0.04);
    b.Add(BoxFromTo(-hw, hw, height - 0.001f, height + lid, -hd + 0.1f, hd));
    const float feeder = Uniform(rng, 0.05, 0.09);
    b.Add(BoxFromTo(-hw + 0.02f, -hw + 0.6f * 2 * hw, height + lid - 0.001f, height + lid + feeder,
                    0.2f * hd, hd));
    TriangleMesh input = BoxFromTo(-0.5f * hw, 0.5f * hw, 0.0f, 0.005f, 0.0f, 0.6f * hd);
    TransformPart(RotationX(-0.35f), {-0.2f * hw, height + lid + feeder, 0.3f * hd}, &input);
    b.Add(input);
    b.Add(BoxFromTo(-hw + 0.01f, hw - 0.01f, 0.01f, 0.12f, -hd - 0.012f, -hd + 0.01f));
  }
  return b.Finish();
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Washers (04554684): front loaders with a round door (seal ring and glass), top loaders with a
// lid and a raised console at the back, and stacked washer-dryer pairs.
namespace {

// A round door centred at (0, y) on the front face z = face_z: a ring and a glass dome.
void AddRoundDoor(float y, float face_z, float radius, ModelBuilder* b) {
  TriangleMesh ring = Torus({0, 0, 0}, radius, 0.035f, kRoundSides, kRodSides);
  TriangleMesh glass =
      Lathe({{radius - 0.01f, 0.0f}, {radius * 0.8f, 0.04f}, {radius * 0.4f, 0.06f}}, kRoundSides);
  // (x, y, z) -> (x, z, -y): the door's axis (Y) turns to face the front (-Z).
  Eigen::Matrix3f face_front;
  face_front << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  TransformPart(face_front, {0.0f, y, face_z - 0.02f}, &ring);
  TransformPart(face_front, {0.0f, y, face_z - 0.005f}, &glass);
  b->Add(ring);
  b->Add(glass);
}

// A front-loading unit from y0 to y1 with its control strip at the top.
void AddFrontLoader(float hw, float hd, float y0, float y1, Rng* rng, ModelBuilder* b) {
  b->Add(BoxFromTo(-hw, hw, y0, y1, -hd, hd));
  const float strip = Uniform(rng, 0.08, 0.14);
  const float door_r = std::min(0.42f * (y1 - y0 - strip), 0.8f * hw);
  AddRoundDoor(y0 + 0.47f * (y1 - y0 - strip), -hd, door_r, b);
  b->Add(BoxFromTo(-hw + 0.02f, hw - 0.02f, y1 - strip, y1 - 0.01f, -hd - 0.012f, -hd + 0.001f));
  b->Add(Rod({0.5f * hw, y1 - 0.5f * strip, -hd - 0.01f},
             {0.5f * hw, y1 - 0.5f * strip, -hd - 0.04f}, 0.025f, kRoundSides));
  b->Add(BoxFromTo(-hw + 0.03f, -hw + 0.25f, y1 - strip + 0.01f, y1 - 0.02f, -hd - 0.02f,
                   -hd - 0.008f));
}

GeneratedShape GenerateWasher(Rng* rng) {
  ModelBuilder b("washer");
  const int kind = ChooseIndex(rng, {0.55, 0.25, 0.2});
  static const char* kNames[] = {"front_loader", "top_loader", "stacked"};
  b.Tag(kNames[kind]);
  const float hw = 0.5f * Uniform(rng, 0.58, 0.7), hd = 0.5f * Uniform(rng, 0.52, 0.7);
  const float unit = Uniform(rng, 0.82, 0.9), feet = 0.02f;
  for (float sx : {-1.0f, 1.0f}) {
    for (float sz : {-1.0f, 1.0f}) {
      b.Add(
          Cylinder({sx * (hw - 0.05f), 0.0f, sz * (hd - 0.05f)}, 0.02f, feet + 0.005f, kRodSides));
    }
  }
  if (kind == 1) {
    b.Add(BoxFromTo(-hw, hw, feet, unit, -hd, hd));
    b.Add(
        BoxFromTo(-hw + 0.03f, hw - 0.03f, unit - 0.001f, unit + 0.015f, -hd + 0.03f, hd - 0.18f));
    const float console = Uniform(rng, 0.12, 0.22), console_depth = Uniform(rng, 0.1, 0.16);
    b.Add(BoxFromTo(-hw, hw, unit - 0.01f, unit + console, hd - console_depth, hd));
    for (float x : {-0.6f * hw, 0.6f * hw}) {
      const float z = hd - console_depth;
      b.Add(Rod({x, unit + 0.5f * console, z + 0.005f}, {x, unit + 0.5f * console, z - 0.03f},
                0.025f, kRoundSides));
    }
    return b.Finish();
  }
  AddFrontLoader(hw, hd, feet, unit, rng, &b);
  if (kind == 2) AddFrontLoader(hw, hd, unit + 0.01f, 2.0f * unit - feet, rng, &b);
  return b.Finish();
}

}  // namespace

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
