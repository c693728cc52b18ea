#include "caoa/io/vox_mesh.h"

#include <cmath>

#include "caoa/util/check.h"

namespace caoa {

void VoxMeshOptions::Check() const {
  CAOA_CHECK(std::isfinite(level_voxels) && level_voxels > 0.0 && level_voxels < 4.0)
      << "vox mesh level " << level_voxels << " voxels: expected a value in (0, 4)";
}

DenseGrid UnsignedDistanceInVoxels(const VoxGrid& grid) {
  DenseGrid field;
  field.dims = grid.dims;
  field.values.resize(grid.distances.size());
  for (size_t i = 0; i < grid.distances.size(); ++i) {
    field.values[i] = static_cast<float>(std::abs(grid.distances[i]) * kPoolVoxHalfExtentVoxels);
  }
  return field;
}

TriangleMesh GridMeshFromVox(const VoxGrid& grid, const VoxMeshOptions& options,
                             const std::string& path) {
  options.Check();
  const DenseGrid field = UnsignedDistanceInVoxels(grid);
  TriangleMesh mesh = ExtractIsosurface(field, options.level_voxels);
  CAOA_CHECK_INPUT(!mesh.empty(), path,
                   "the distance field never comes within " << options.level_voxels
                                                            << " voxel of a surface (no mesh)");
  if (options.project_to_surface) ProjectOntoZeroSet(field, options.level_voxels, &mesh);
  return mesh;
}

VoxModelFrame ModelFrameFromUnitDiagonal(const TriangleMesh& grid_mesh) {
  const Aabb box = Aabb::FromPoints(grid_mesh.vertices);
  const double diagonal = box.Extent().cast<double>().norm();
  CAOA_CHECK(diagonal > 0.0) << "a mesh without extent";
  VoxModelFrame frame;
  frame.scale = 1.0 / diagonal;
  frame.offset = -frame.scale * box.Center().cast<double>();
  return frame;
}

TriangleMesh ModelMeshFromVox(const VoxGrid& grid, const VoxModelFrame& frame,
                              const VoxMeshOptions& options, const std::string& path) {
  TriangleMesh mesh = GridMeshFromVox(grid, options, path);
  TransformMesh(frame.ModelFromGrid(), &mesh);
  return mesh;
}

}  // namespace caoa
