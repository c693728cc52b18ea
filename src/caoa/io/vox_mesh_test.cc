#include "caoa/io/vox_mesh.h"

#include <gtest/gtest.h>

#include <cmath>

#include "caoa/geometry/chamfer.h"
#include "caoa/geometry/sampling.h"
#include "caoa/io/obj.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

// An unsigned distance field (in normalised units of 14 voxels) of a sphere of radius 10 voxels
// centred in a 32^3 grid.
VoxGrid SphereField() {
  VoxGrid grid;
  grid.dims = Eigen::Vector3i::Constant(32);
  grid.voxel_size = 1.0f / 14.0f;
  for (int z = 0; z < 32; ++z) {
    for (int y = 0; y < 32; ++y) {
      for (int x = 0; x < 32; ++x) {
        const double r = (Eigen::Vector3d(x, y, z) - Eigen::Vector3d::Constant(16)).norm();
        grid.distances.push_back(static_cast<float>(std::abs(r - 10.0) / 14.0));
      }
    }
  }
  return grid;
}

double MeanRadiusError(const TriangleMesh& mesh) {
  double sum = 0.0;
  for (const Vector3f& v : mesh.vertices) {
    sum += std::abs((v.cast<double>() - Eigen::Vector3d::Constant(16)).norm() - 10.0);
  }
  return sum / mesh.vertices.size();
}

TEST(VoxMesh, ProjectionCollapsesTheShellOntoTheSphere) {
  const VoxGrid grid = SphereField();
  VoxMeshOptions raw;
  raw.project_to_surface = false;
  const TriangleMesh shell = GridMeshFromVox(grid, raw, "sphere.vox");
  // Two shells, at radius 9.5 and 10.5.
  EXPECT_NEAR(MeanRadiusError(shell), 0.5, 0.05);
  const TriangleMesh projected = GridMeshFromVox(grid, VoxMeshOptions(), "sphere.vox");
  EXPECT_EQ(projected.NumFaces(), shell.NumFaces());
  EXPECT_LT(MeanRadiusError(projected), 0.05);
}

TEST(VoxMesh, AFieldWithoutSurfaceIsAnInputError) {
  VoxGrid grid = SphereField();
  for (float& d : grid.distances) d = 1.0f;
  try {
    GridMeshFromVox(grid, VoxMeshOptions(), "far.vox");
    ADD_FAILURE() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("far.vox"), std::string::npos);
  }
  VoxMeshOptions bad;
  bad.level_voxels = -1.0;
  EXPECT_THROW(bad.Check(), Error);
}

TEST(VoxMesh, UnitDiagonalFrameNormalisesTheBox) {
  const TriangleMesh mesh = GridMeshFromVox(SphereField(), VoxMeshOptions(), "sphere.vox");
  TriangleMesh model = mesh;
  TransformMesh(ModelFrameFromUnitDiagonal(mesh).ModelFromGrid(), &model);
  const Aabb box = Aabb::FromPoints(model.vertices);
  EXPECT_NEAR(box.Extent().norm(), 1.0, 1e-5);
  EXPECT_LT(box.Center().norm(), 1e-5);
}

}  // namespace
}  // namespace caoa
