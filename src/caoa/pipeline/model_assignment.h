// Assigning CAD models to the objects of one scan when the scan's model counts are known.
//
// Scan2CAD's cad_appearances lists how many times each model occurs in a scan, and the
// benchmark skips a prediction of a model beyond that count. Choosing every object's model on
// its own (the most similar descriptor) gives, for a room with five chairs of two models, often
// five of one model, and the extra ones are lost. Choosing them jointly (a minimum-cost
// assignment of objects to model slots) keeps every prediction within the counts.
//
//   std::vector<int> slot_of_object = MinCostAssignment(cost);  // cost: objects x slots
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace caoa {

// Rows are assigned to distinct columns so that the sum of the chosen costs is minimal (the
// Hungarian method with potentials, O(rows^2 * cols)); +infinity marks a forbidden pair.
// Returns the column of every row, or -1 for rows left out: when there are more rows than
// columns, or a row whose every allowed column went to others. Deterministic: ties are broken by
// the lower index. Throws caoa::Error on NaN or -infinity costs.
std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost);

// One object's candidate models with the cost of giving it each of them (lower is better).
struct ModelCandidates {
  std::vector<std::string> keys;
  std::vector<double> costs;  // Same size as keys; finite.
};

// The model of every object: the cheapest overall assignment in which model `key` goes to at
// most `count_of(key)` objects, `counts` listing each allowed key once per occurrence (the
// scan's cad_appearances as a multiset). An object that gets no slot (its category has more
// objects than listed models) keeps its own cheapest candidate. Objects without candidates get
// "". Keys of candidates that are absent from `counts` are not limited. With `got_slot`, it
// tells for each object whether its model is within the counts (or unlimited).
std::vector<std::string> AssignModels(const std::vector<ModelCandidates>& objects,
                                      const std::vector<std::string>& counts,
                                      std::vector<bool>* got_slot = nullptr);

}  // namespace caoa
