#include "caoa/pipeline/model_assignment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "caoa/util/check.h"

namespace caoa {

std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost) {
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      CAOA_CHECK(!std::isnan(cost(r, c)) && cost(r, c) != -std::numeric_limits<double>::infinity())
          << "assignment cost (" << r << ", " << c << ") is " << cost(r, c);
    }
  }
  std::vector<int> column_of_row(rows, -1);
  if (rows == 0 || cols == 0) return column_of_row;

  // Square problem of size n: the padding rows / columns cost 0 (a padded row is "unassigned",
  // a row matched to a padded column too). Forbidden pairs get a finite cost larger than any
  // assignment of allowed ones, so they are taken only when nothing else is possible; they are
  // reported as -1.
  const int n = std::max(rows, cols);
  double largest = 0.0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (std::isfinite(cost(r, c))) largest = std::max(largest, std::abs(cost(r, c)));
    }
  }
  const double forbidden = 2.0 * (largest + 1.0) * (n + 1);
  const auto at = [&](int r, int c) -> double {
    if (r >= rows || c >= cols) return 0.0;
    return std::isfinite(cost(r, c)) ? cost(r, c) : forbidden;
  };

  // Shortest augmenting paths with row / column potentials (1-based, column 0 is the source).
  const double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> row_potential(n + 1, 0.0), col_potential(n + 1, 0.0);
  std::vector<int> row_of_col(n + 1, 0), previous_col(n + 1, 0);
  for (int r = 1; r <= n; ++r) {
    row_of_col[0] = r;
    int col = 0;
    std::vector<double> slack(n + 1, kInf);
    std::vector<bool> used(n + 1, false);
    do {
      used[col] = true;
      const int row = row_of_col[col];
      double delta = kInf;
      int next_col = 0;
      for (int c = 1; c <= n; ++c) {
        if (used[c]) continue;
        const double reduced = at(row - 1, c - 1) - row_potential[row] - col_potential[c];
        if (reduced < slack[c]) {
          slack[c] = reduced;
          previous_col[c] = col;
        }
        if (slack[c] < delta) {
          delta = slack[c];
          next_col = c;
        }
      }
      for (int c = 0; c <= n; ++c) {
        if (used[c]) {
          row_potential[row_of_col[c]] += delta;
          col_potential[c] -= delta;
        } else {
          slack[c] -= delta;
        }
      }
      col = next_col;
    } while (row_of_col[col] != 0);
    do {
      const int before = previous_col[col];
      row_of_col[col] = row_of_col[before];
      col = before;
    } while (col != 0);
  }
  for (int c = 1; c <= n; ++c) {
    const int r = row_of_col[c] - 1;
    if (r < rows && c - 1 < cols && std::isfinite(cost(r, c - 1))) column_of_row[r] = c - 1;
  }
  return column_of_row;
}

std::vector<std::string> AssignModels(const std::vector<ModelCandidates>& objects,
                                      const std::vector<std::string>& counts,
                                      std::vector<bool>* got_slot) {
  std::map<std::string, int> limit;
  for (const std::string& key : counts) ++limit[key];

  std::vector<std::string> chosen(objects.size());
  // Each object's cheapest candidate: the answer for unlimited keys and the fallback.
  for (size_t i = 0; i < objects.size(); ++i) {
    const ModelCandidates& object = objects[i];
    CAOA_CHECK(object.keys.size() == object.costs.size()) << "candidate keys and costs differ";
    double best = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < object.keys.size(); ++k) {
      CAOA_CHECK(std::isfinite(object.costs[k])) << "candidate cost " << object.costs[k];
      if (object.costs[k] < best) {
        best = object.costs[k];
        chosen[i] = object.keys[k];
      }
    }
  }
  if (got_slot != nullptr) {
    got_slot->assign(objects.size(), false);
    for (size_t i = 0; i < objects.size(); ++i) (*got_slot)[i] = !chosen[i].empty();
  }
  if (limit.empty()) return chosen;

  // Slots: one column per listed occurrence of a key, plus one unlimited column per object for
  // each key that `counts` does not list (so such keys never compete).
  std::vector<std::string> slot_key;
  for (const auto& [key, count] : limit) slot_key.insert(slot_key.end(), count, key);
  const int limited_slots = static_cast<int>(slot_key.size());
  const int rows = static_cast<int>(objects.size());
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(rows, limited_slots + rows,
                                                   std::numeric_limits<double>::infinity());
  std::vector<std::string> free_key(rows);
  for (int i = 0; i < rows; ++i) {
    const ModelCandidates& object = objects[i];
    double best_free = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < object.keys.size(); ++k) {
      const std::string& key = object.keys[k];
      if (limit.count(key)) {
        for (int s = 0; s < limited_slots; ++s) {
          if (slot_key[s] == key) cost(i, s) = object.costs[k];
        }
      } else if (object.costs[k] < best_free) {
        best_free = object.costs[k];
        free_key[i] = key;
      }
    }
    cost(i, limited_slots + i) = best_free;
  }
  const std::vector<int> slot_of_object = MinCostAssignment(cost);
  for (int i = 0; i < rows; ++i) {
    const int slot = slot_of_object[i];
    if (got_slot != nullptr) (*got_slot)[i] = slot >= 0 && !chosen[i].empty();
    if (slot < 0) continue;  // No slot left: keeps its cheapest candidate.
    chosen[i] = slot < limited_slots ? slot_key[slot] : free_key[i];
  }
  return chosen;
}

}  // namespace caoa
