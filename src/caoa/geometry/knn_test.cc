#include "caoa/geometry/knn.h"

#include <gtest/gtest.h>

#include <cmath>

#include "caoa/geometry/chamfer.h"
#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

Points RandomPoints(size_t n, Rng* rng) {
  Points points(n);
  for (Vector3f& p : points) p = Vector3f(rng->Uniform(), rng->Uniform(), rng->Uniform());
  return points;
}

TEST(KdTree, MatchesBruteForce) {
  Rng rng(9);
  const Points reference = RandomPoints(3000, &rng);
  const Points queries = RandomPoints(500, &rng);
  const KdTree tree(reference);
  std::vector<int> indices;
  std::vector<float> distances;
  tree.NearestAll(queries, &indices, &distances);
  for (size_t i = 0; i < queries.size(); ++i) {
    float best = 1e9f;
    int best_index = -1;
    for (size_t j = 0; j < reference.size(); ++j) {
      const float d = (queries[i] - reference[j]).squaredNorm();
      if (d < best) {
        best = d;
        best_index = static_cast<int>(j);
      }
    }
    EXPECT_EQ(indices[i], best_index);
    EXPECT_NEAR(distances[i], best, 1e-7f);
  }
  const std::vector<int> knn = tree.KNearest(queries[0], 5);
  ASSERT_EQ(knn.size(), 5u);
  EXPECT_EQ(knn[0], indices[0]);
  const std::vector<int> radius = tree.WithinRadius(queries[0], 0.1f);
  for (int j : radius) EXPECT_LE((reference[j] - queries[0]).norm(), 0.1f + 1e-6f);
}

TEST(KdTree, NearestWithinAgreesWithNearestUpToTheBound) {
  Rng rng(12);
  const Points reference = RandomPoints(400, &rng);
  Points queries = RandomPoints(300, &rng);
  for (Vector3f& q : queries) q = 1.6f * q - Vector3f::Constant(0.3f);  // Some far outside.
  const KdTree tree(reference);
  std::vector<int> all, within;
  std::vector<float> all_d2, within_d2;
  tree.NearestAll(queries, &all, &all_d2);
  const float bound = 0.08f;
  tree.NearestAllWithin(queries, bound, &within, &within_d2);
  int inside = 0, outside = 0;
  for (size_t i = 0; i < queries.size(); ++i) {
    if (all_d2[i] < bound * bound) {
      ++inside;
      EXPECT_EQ(within[i], all[i]) << i;
      EXPECT_FLOAT_EQ(within_d2[i], all_d2[i]) << i;
    } else {
      ++outside;
      EXPECT_EQ(within[i], -1) << i;
      EXPECT_TRUE(std::isinf(within_d2[i])) << i;
    }
  }
  EXPECT_GT(inside, 20);  // Both cases occur.
  EXPECT_GT(outside, 20);
  const KdTree empty{Points{}};
  empty.NearestAllWithin(queries, bound, &within, nullptr);
  EXPECT_EQ(within, std::vector<int>(queries.size(), -1));
  EXPECT_THROW(tree.NearestAllWithin(queries, 0.0f, &within, nullptr), Error);
}

TEST(KdTree, EmptyTree) {
  const KdTree tree{Points{}};
  EXPECT_EQ(tree.Nearest(Vector3f::Zero()), -1);
  EXPECT_TRUE(tree.WithinRadius(Vector3f::Zero(), 1.0f).empty());
}

TEST(Chamfer, KnownValues) {
  const Points a = {{0, 0, 0}, {1, 0, 0}};
  const Points b = {{0, 0, 0.5f}};
  const ChamferDistances cd = ComputeChamfer(a, b);
  // a -> b: 0.5 and sqrt(1.25); b -> a: 0.5.
  EXPECT_NEAR(cd.a_to_b_l1, (0.5 + std::sqrt(1.25)) / 2, 1e-6);
  EXPECT_NEAR(cd.b_to_a_l1, 0.5, 1e-6);
  EXPECT_NEAR(cd.l1, 0.5 * ((0.5 + std::sqrt(1.25)) / 2 + 0.5), 1e-6);
  EXPECT_NEAR(cd.l2, (0.25 + 1.25) / 2 + 0.25, 1e-6);
  EXPECT_NEAR(cd.ReportedL1(), 1000 * cd.l1, 1e-9);
  EXPECT_NEAR(ComputeChamfer(a, a).l1, 0.0, 1e-12);
  EXPECT_THROW(ComputeChamfer(a, Points{}), Error);
}

TEST(Chamfer, LargeSetsUseTreeAndAgreeWithBruteForce) {
  Rng rng(4);
  const Points a = RandomPoints(1000, &rng);
  const Points b = RandomPoints(1200, &rng);
  const ChamferDistances cd = ComputeChamfer(a, b);
  double sum = 0;
  for (const Vector3f& p : a) {
    float best = 1e9f;
    for (const Vector3f& q : b) best = std::min(best, (p - q).squaredNorm());
    sum += std::sqrt(best);
  }
  EXPECT_NEAR(cd.a_to_b_l1, sum / a.size(), 1e-6);
}

}  // namespace
}  // namespace caoa
