// A small random-forest classifier (Breiman 2001): bootstrap samples, Gini splits over a random
// subset of the features at every node, leaves holding class frequencies. It is the segmenter's
// cluster classifier: it trains in seconds on a few thousand feature vectors on one core, needs
// no feature scaling (sizes in metres beside fractions), is deterministic for a seed (each tree
// draws from its own DeriveSeed stream, so the thread count does not change the result) and
// serialises to a compact JSON object.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "caoa/io/json.h"

namespace caoa {

struct ForestOptions {
  int num_trees = 64;
  int max_depth = 14;
  int min_samples_leaf = 2;    // A split leaves at least this many samples on each side.
  int features_per_split = 0;  // 0: round(sqrt(number of features)).
  // Weight every class by n / (k n_c) so that rare classes (sofa, bookshelf) count as much as
  // frequent ones in the Gini criterion.
  bool balance_classes = true;
  uint64_t seed = 1;
  int num_threads = 1;  // Trees are trained in parallel (OpenMP); results do not depend
                        // on it.
  void Check() const;   // Throws InputError.
};

class RandomForest {
 public:
  struct Node {
    int feature = -1;     // -1: leaf.
    float threshold = 0;  // Go left when x[feature] <= threshold.
    int left = -1, right = -1;
    int leaf = -1;  // Index into leaf_probabilities_ for leaves.
  };

  RandomForest() = default;

  // features: one row per sample (all rows the same length); labels in [0, num_classes).
  static RandomForest Train(const std::vector<std::vector<float>>& features,
                            const std::vector<int>& labels, int num_classes,
                            const ForestOptions& options);

  // Mean of the trees' leaf class frequencies (sums to 1). Requires a trained forest and
  // x.size() == num_features().
  std::vector<float> PredictProbabilities(const std::vector<float>& x) const;

  int num_classes() const { return num_classes_; }
  int num_features() const { return num_features_; }
  int num_trees() const { return static_cast<int>(trees_.size()); }
  size_t num_nodes() const;
  bool empty() const { return trees_.empty(); }

  // A JSON object ({"num_classes", "num_features", "trees": [...]}) and back, or its compact
  // text. FromJson / FromJsonText throw InputError(path_for_errors, reason) on any malformed
  // content (wrong shapes, child indices out of range or not below their parent, classes out of
  // range, non-finite numbers).
  Json ToJson() const;
  std::string ToJsonText() const;
  static RandomForest FromJson(const Json& json, const std::string& path_for_errors);
  static RandomForest FromJsonText(const std::string& text, const std::string& path_for_errors);

 private:
  int num_classes_ = 0;
  int num_features_ = 0;
  std::vector<std::vector<Node>> trees_;
  // Per tree, per leaf: the class frequencies (num_classes_ floats).
  std::vector<std::vector<std::vector<float>>> leaf_probabilities_;
};

}  // namespace caoa
