#include "caoa/pipeline/model_assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include "caoa/util/check.h"

namespace caoa {
namespace {

constexpr double kForbidden = std::numeric_limits<double>::infinity();

// The best total over all injective maps of rows to columns, trying every permutation; rows
// beyond the columns, or on forbidden pairs, count as unassigned. Maximises the number of
// assigned rows first, then minimises their cost, like MinCostAssignment.
std::pair<int, double> BruteForce(const Eigen::MatrixXd& cost) {
  const int rows = cost.rows(), cols = cost.cols();
  const int n = std::max(rows, cols);
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::pair<int, double> best = {-1, 0.0};
  do {
    int assigned = 0;
    double total = 0.0;
    for (int r = 0; r < rows; ++r) {
      if (perm[r] < cols && std::isfinite(cost(r, perm[r]))) {
        ++assigned;
        total += cost(r, perm[r]);
      }
    }
    if (assigned > best.first || (assigned == best.first && total < best.second - 1e-12)) {
      best = {assigned, total};
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

std::pair<int, double> Evaluate(const Eigen::MatrixXd& cost, const std::vector<int>& columns) {
  std::vector<bool> used(cost.cols(), false);
  int assigned = 0;
  double total = 0.0;
  for (int r = 0; r < cost.rows(); ++r) {
    if (columns[r] < 0) continue;
    EXPECT_FALSE(used[columns[r]]) << "column " << columns[r] << " used twice";
    used[columns[r]] = true;
    EXPECT_TRUE(std::isfinite(cost(r, columns[r])));
    ++assigned;
    total += cost(r, columns[r]);
  }
  return {assigned, total};
}

TEST(MinCostAssignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  std::bernoulli_distribution forbid(0.3);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + trial % 6, cols = 1 + (trial / 6) % 6;
    Eigen::MatrixXd cost(rows, cols);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) cost(r, c) = forbid(rng) ? kForbidden : value(rng);
    }
    const std::pair<int, double> expected = BruteForce(cost);
    const std::pair<int, double> got = Evaluate(cost, MinCostAssignment(cost));
    ASSERT_EQ(got.first, expected.first) << "trial " << trial << "\n" << cost;
    ASSERT_NEAR(got.second, expected.second, 1e-9) << "trial " << trial << "\n" << cost;
  }
}

TEST(MinCostAssignment, PrefersTheGlobalOptimumToGreedyChoices) {
  // Greedy by row would give row 0 column 0 (cost 1) and row 1 column 1 (cost 10): 11 in all.
  Eigen::MatrixXd cost(2, 2);
  cost << 1, 2, 3, 10;
  EXPECT_EQ(MinCostAssignment(cost), (std::vector<int>{1, 0}));
}

TEST(MinCostAssignment, EmptyAndInvalidInputs) {
  EXPECT_TRUE(MinCostAssignment(Eigen::MatrixXd(0, 3)).empty());
  EXPECT_EQ(MinCostAssignment(Eigen::MatrixXd(2, 0)), (std::vector<int>{-1, -1}));
  Eigen::MatrixXd nan_cost(1, 1);
  nan_cost << std::nan("");
  EXPECT_THROW(MinCostAssignment(nan_cost), Error);
  Eigen::MatrixXd negative_infinity(1, 1);
  negative_infinity << -kForbidden;
  EXPECT_THROW(MinCostAssignment(negative_infinity), Error);
}

TEST(AssignModels, KeepsEveryModelWithinItsCount) {
  // Four chairs, all most similar to model "a", but the scan has one "a" and three "b".
  std::vector<ModelCandidates> chairs(4);
  for (int i = 0; i < 4; ++i) {
    chairs[i].keys = {"chair_a", "chair_b"};
    chairs[i].costs = {-0.9 + 0.01 * i, -0.5};
  }
  // Giving up "a" costs chair i 0.40 - 0.01 i: the cheapest assignment gives "a" to chair 0.
  const std::vector<std::string> counts = {"chair_a", "chair_b", "chair_b", "chair_b"};
  const std::vector<std::string> chosen = AssignModels(chairs, counts);
  EXPECT_EQ(chosen, (std::vector<std::string>{"chair_a", "chair_b", "chair_b", "chair_b"}));
  // Without counts every chair takes its cheapest model.
  EXPECT_EQ(AssignModels(chairs, {}), (std::vector<std::string>(4, "chair_a")));
}

TEST(AssignModels, ObjectsBeyondTheCountsKeepTheirCheapestModel) {
  // Three tables, one listed table model, and one table model the scan does not list.
  std::vector<ModelCandidates> tables(3);
  for (int i = 0; i < 3; ++i) {
    tables[i].keys = {"table_listed"};
    tables[i].costs = {0.1 * (i + 1)};
  }
  tables[2].keys.push_back("table_unlisted");
  tables[2].costs.push_back(0.5);
  ModelCandidates nothing;
  tables.push_back(nothing);
  std::vector<bool> got_slot;
  const std::vector<std::string> chosen = AssignModels(tables, {"table_listed"}, &got_slot);
  ASSERT_EQ(chosen.size(), 4u);
  EXPECT_EQ(chosen[0], "table_listed");    // The cheapest of the three takes the one slot.
  EXPECT_EQ(chosen[1], "table_listed");    // No slot left: its own cheapest (beyond the count).
  EXPECT_EQ(chosen[2], "table_unlisted");  // An unlimited key instead of nothing.
  EXPECT_EQ(chosen[3], "");
  EXPECT_EQ(got_slot, (std::vector<bool>{true, false, true, false}));
  AssignModels(tables, {}, &got_slot);  // Without counts every object with a candidate has one.
  EXPECT_EQ(got_slot, (std::vector<bool>{true, true, true, false}));
}

TEST(AssignModels, RejectsMismatchedCandidates) {
  ModelCandidates bad;
  bad.keys = {"a", "b"};
  bad.costs = {0.1};
  EXPECT_THROW(AssignModels({bad}, {"a"}), Error);
  bad.costs = {0.1, std::nan("")};
  EXPECT_THROW(AssignModels({bad}, {"a"}), Error);
}

}  // namespace
}  // namespace caoa
