// A `.vox` distance field of the CAD pool as a triangle mesh in the ShapeNet model_normalized
// frame (library caoa_vox_mesh: io + the VTK isosurface of geometry/isosurface.h; the plain
// reader io/vox.h does not link VTK).
//
// The mesh: the isosurface of |d| (in voxels) at `level_voxels`, a closed shell around the
// surface the field measures distances to, each vertex then moved `level_voxels` down the
// field's gradient back onto that surface (ProjectOntoZeroSet), mapped to the model frame by
// ModelFrameFromBox (the model's Scan2CAD box) or, for models no annotation has a box for, by
// ModelFrameFromUnitDiagonal.
#pragma once

#include "caoa/geometry/isosurface.h"
#include "caoa/geometry/types.h"
#include "caoa/io/vox.h"

namespace caoa {

struct VoxMeshOptions {
  // Isosurface level of |d| in voxels. Half a voxel: below it the surface of a 32^3 field breaks
  // into pieces where the surface passes between voxel centres (|d| at the nearest centre can be
  // up to half a voxel diagonal, 0.87), far above it thin parts (chair legs) merge.
  double level_voxels = 0.5;
  // Move the vertices back onto the zero set (off: the raw shell, `level_voxels` outside).
  bool project_to_surface = true;
  void Check() const;  // Throws caoa::Error naming the bad option.
};

// |d| in voxels (the pool's distances are in units of max(bbox) = 14 voxels), as a dense grid.
DenseGrid UnsignedDistanceInVoxels(const VoxGrid& grid);

// The mesh in voxel coordinates. Throws InputError naming `path` when the field never comes
// within the level of a surface (an empty mesh).
TriangleMesh GridMeshFromVox(const VoxGrid& grid, const VoxMeshOptions& options,
                             const std::string& path);

// For a model without a Scan2CAD box: ShapeNetCore v2's normalisation (box diagonal 1), box
// centre at the origin, the box taken from `grid_mesh` (GridMeshFromVox). An estimate: the real
// models' box centres are up to 0.34 off the origin (S2C `center`), so a mesh meshed this way is
// right in shape and size, not in position; the import marks such models.
VoxModelFrame ModelFrameFromUnitDiagonal(const TriangleMesh& grid_mesh);

// GridMeshFromVox mapped by `frame` into the model frame.
TriangleMesh ModelMeshFromVox(const VoxGrid& grid, const VoxModelFrame& frame,
                              const VoxMeshOptions& options, const std::string& path);

}  // namespace caoa
