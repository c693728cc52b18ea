// Point normals estimated from the neighbourhood of each point.
#pragma once

#include "caoa/geometry/types.h"

namespace caoa {

// Unoriented unit normals by PCA of the `neighbors` nearest points (the normal of points without
// enough neighbours is +Z). Deterministic.
Points EstimateNormals(const Points& points, int neighbors = 16);

}  // namespace caoa
