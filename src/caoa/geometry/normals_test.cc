#include "caoa/geometry/normals.h"

#include <gtest/gtest.h>

#include <cmath>

#include "caoa/util/check.h"

namespace caoa {
namespace {

// A 20 x 20 grid in the plane through the origin with unit normal `normal`.
Points PlaneGrid(const Vector3f& normal) {
  const Vector3f u = normal.unitOrthogonal();
  const Vector3f v = normal.cross(u);
  Points points;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) points.push_back(0.05f * (i * u + j * v));
  }
  return points;
}

TEST(Normals, PointsOfAPlaneGetThePlaneNormalUpToSign) {
  const Vector3f normal = Vector3f(1, 2, 3).normalized();
  const Points points = PlaneGrid(normal);
  const Points normals = EstimateNormals(points, 8);
  ASSERT_EQ(normals.size(), points.size());
  for (const Vector3f& n : normals) {
    EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
    EXPECT_NEAR(std::abs(n.dot(normal)), 1.0f, 1e-4f);
  }
  // Deterministic: the same input gives the same normals, bit for bit.
  EXPECT_EQ(EstimateNormals(points, 8), normals);
}

TEST(Normals, TooFewPointsOrCollinearNeighboursGivePlusZ) {
  for (const Vector3f& n : EstimateNormals({{0, 0, 0}, {1, 0, 0}})) EXPECT_EQ(n, Vector3f::UnitZ());
  Points line;
  for (int i = 0; i < 10; ++i) line.push_back({0.1f * i, 0, 0});
  for (const Vector3f& n : EstimateNormals(line, 4)) EXPECT_EQ(n, Vector3f::UnitZ());
  EXPECT_TRUE(EstimateNormals({}).empty());
  EXPECT_THROW(EstimateNormals(line, 2), Error);
}

}  // namespace
}  // namespace caoa
