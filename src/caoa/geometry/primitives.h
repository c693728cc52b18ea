// Closed, outward-wound primitive meshes used to build procedural geometry.
#pragma once

#include "caoa/geometry/types.h"

namespace caoa {

// Axis-aligned box between `min` and `max` (12 triangles).
TriangleMesh MakeBox(const Vector3f& min, const Vector3f& max);
// Cylinder along +Y (Y-up CAD convention) from y0 to y1, `segments` around, with caps.
TriangleMesh MakeCylinderY(const Vector3f& base_center, float radius, float height, int segments);
// The same along +Z (scan convention, Z up).
TriangleMesh MakeCylinderZ(const Vector3f& base_center, float radius, float height, int segments);

}  // namespace caoa
