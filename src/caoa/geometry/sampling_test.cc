#include "caoa/geometry/sampling.h"

#include <gtest/gtest.h>

#include "caoa/util/check.h"
#include <set>

namespace caoa {
namespace {

// Two triangles: the unit square in z = 0, and a triangle of area 2 in z = 1.
TriangleMesh TwoPartMesh() {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {2, 0, 1}, {0, 2, 1}};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}};
  return mesh;
}

TEST(Sampling, SurfaceSamplesAreAreaWeighted) {
  Rng rng(11);
  const Points samples = SampleSurfaceUniform(TwoPartMesh(), 30000, &rng);
  ASSERT_EQ(samples.size(), 30000u);
  int upper = 0;
  for (const Vector3f& p : samples) {
    if (p.z() > 0.5f) {
      ++upper;
      EXPECT_LE(p.x() + p.y(), 2.0f + 1e-5f);
    } else {
      EXPECT_GE(p.x(), -1e-6f);
      EXPECT_LE(p.x(), 1.0f + 1e-6f);
    }
  }
  // Area 2 of a total 3.
  EXPECT_NEAR(upper / 30000.0, 2.0 / 3.0, 0.015);
}

TEST(Sampling, DeterministicForSeed) {
  Rng a(5), b(5);
  EXPECT_EQ(SampleSurfaceUniform(TwoPartMesh(), 100, &a), SampleSurfaceUniform(TwoPartMesh(), 100, &b));
}

TEST(Sampling, EmptyMeshThrows) {
  Rng rng(1);
  EXPECT_THROW(SampleSurfaceUniform(TriangleMesh(), 10, &rng), Error);
}

TEST(Sampling, VoxelDownsampleKeepsOnePerVoxel) {
  Points points;
  for (int i = 0; i < 10; ++i) points.emplace_back(0.01f * i, 0.0f, 0.0f);  // One 0.1 voxel.
  points.emplace_back(0.55f, 0.0f, 0.0f);
  const Points kept = VoxelDownsample(points, 0.1f);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_NEAR(kept[0].x(), 0.04f, 0.011f);  // Closest to the voxel mean 0.045.
}

TEST(Sampling, FarthestPointSamplingSpreads) {
  Points points = {{0, 0, 0}, {0.01f, 0, 0}, {1, 0, 0}, {0.5f, 0, 0}};
  const std::vector<int> chosen = FarthestPointSampleIndices(points, 3, 0);
  EXPECT_EQ(chosen, (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(FarthestPointSampleIndices(points, 10).size(), 4u);
}

TEST(Sampling, ResampleToFixedSize) {
  Rng rng(2);
  const std::vector<int> fewer = ResampleIndices(10, 4, &rng);
  EXPECT_EQ(fewer.size(), 4u);
  EXPECT_EQ(std::set<int>(fewer.begin(), fewer.end()).size(), 4u);
  const std::vector<int> more = ResampleIndices(3, 8, &rng);
  EXPECT_EQ(more.size(), 8u);
  EXPECT_EQ(std::set<int>(more.begin(), more.end()).size(), 3u);
  EXPECT_THROW(ResampleIndices(0, 8, &rng), Error);
}

TEST(Aabb, GrowAndOverlap) {
  Aabb box = Aabb::FromPoints({{0, 0, 0}, {1, 2, 3}});
  EXPECT_TRUE(box.Extent().isApprox(Vector3f(1, 2, 3)));
  const Aabb grown = box.GrownBy(1.0f);  // Dim_ctxt = Dim_obj + R_ctxt.
  EXPECT_TRUE(grown.Extent().isApprox(Vector3f(2, 3, 4)));
  EXPECT_TRUE(grown.Center().isApprox(box.Center()));
  EXPECT_NEAR(box.IoU(box), 1.0f, 1e-6f);
  EXPECT_TRUE(Aabb().IsEmpty());
}

}  // namespace
}  // namespace caoa
