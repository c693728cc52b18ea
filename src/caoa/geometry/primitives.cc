#include "caoa/geometry/primitives.h"

#include <cmath>

#include "caoa/util/check.h"

namespace caoa {

TriangleMesh MakeBox(const Vector3f& min, const Vector3f& max) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back(i & 1 ? max.x() : min.x(), i & 2 ? max.y() : min.y(),
                               i & 4 ? max.z() : min.z());
  }
  // Two triangles per side, counter-clockwise seen from outside.
  mesh.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return mesh;
}

namespace {
// A cylinder along `axis` (1 = Y, 2 = Z) from the base centre.
TriangleMesh MakeCylinder(const Vector3f& base, float radius, float height, int segments,
                          int axis) {
  CAOA_CHECK(segments >= 3 && radius > 0 && height > 0) << "bad cylinder";
  TriangleMesh mesh;
  const int u = 0;
  const int v = axis == 1 ? 2 : 1;
  auto point = [&](double angle, float along) {
    Vector3f p = base;
    p[u] += radius * static_cast<float>(std::cos(angle));
    p[v] += radius * static_cast<float>(std::sin(angle));
    p[axis] += along;
    return p;
  };
  for (int i = 0; i < segments; ++i) {
    const double angle = 2.0 * M_PI * i / segments;
    mesh.vertices.push_back(point(angle, 0.0f));
    mesh.vertices.push_back(point(angle, height));
  }
  const int bottom_center = static_cast<int>(mesh.vertices.size());
  mesh.vertices.push_back(base);
  Vector3f top = base;
  top[axis] += height;
  mesh.vertices.push_back(top);
  // With axis Y, (u, v) = (x, z) is a left-handed turn seen from +Y; flip to keep outward normals.
  const bool flip = axis == 1;
  auto add = [&](int a, int b, int c) {
    if (flip) std::swap(b, c);
    mesh.faces.emplace_back(a, b, c);
  };
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    const int b0 = 2 * i, t0 = 2 * i + 1, b1 = 2 * j, t1 = 2 * j + 1;
    add(b0, b1, t1);
    add(b0, t1, t0);
    add(bottom_center, b1, b0);
    add(bottom_center + 1, t0, t1);
  }
  return mesh;
}
}  // namespace

TriangleMesh MakeCylinderY(const Vector3f& base_center, float radius, float height, int segments) {
  return MakeCylinder(base_center, radius, height, segments, 1);
}

TriangleMesh MakeCylinderZ(const Vector3f& base_center, float radius, float height, int segments) {
  return MakeCylinder(base_center, radius, height, segments, 2);
}

}  // namespace caoa
