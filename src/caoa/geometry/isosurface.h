// Isosurfaces of a dense scalar grid (VTK's vtkFlyingEdges3D: the well-kept, multithreaded
// successor of marching cubes in VTK, which PCL already pulls in; its output has the same
// triangles as vtkMarchingCubes on the same grid, in less time). Kept in its own library
// (caoa_isosurface) so that the readers of io/ and the fuzz build do not link VTK.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "caoa/geometry/types.h"

namespace caoa {

struct DenseGrid {
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
  std::vector<float> values;  // x fastest, then y, then z; size = dims product.
  float At(int x, int y, int z) const {
    return values[(static_cast<size_t>(z) * dims.y() + y) * dims.x() + x];
  }
  // Trilinear value and gradient (per voxel) at a point in voxel coordinates, clamped to the grid.
  float Sample(const Eigen::Vector3d& p) const;
  Eigen::Vector3d Gradient(const Eigen::Vector3d& p) const;
};

// The triangles where the grid crosses `level`, vertices in voxel coordinates (voxel (x, y, z)
// at point (x, y, z)), zero-area triangles and unused vertices dropped. Empty when the grid
// never crosses the level. Throws caoa::Error on a grid whose value count does not match dims.
TriangleMesh ExtractIsosurface(const DenseGrid& grid, double level);

// Moves each vertex of an isosurface of an unsigned distance field at `level` by `level` down the
// field's gradient, onto the zero set the field measures distances to: the shell that a level
// > 0 puts around the surface (outside and, for enclosed or thin parts, inside) collapses back
// onto it. Vertices whose gradient is too flat to give a direction stay where they are.
void ProjectOntoZeroSet(const DenseGrid& grid, double level, TriangleMesh* mesh);

}  // namespace caoa
