#include "caoa/segment/forest.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>

#include "caoa/io/json.h"
#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

// The shortest "%.*g" text (at most 9 significant digits) that reads back as exactly `value`.
std::string ShortFloat(float value) {
  char buffer[32];
  for (int digits = 1; digits <= 9; ++digits) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", digits, static_cast<double>(value));
    if (std::strtof(buffer, nullptr) == value) break;
  }
  return buffer;
}

// ShortFloat's number typed as a JSON parser reads its text: an integer when the text has no
// fraction or exponent ("1", "-0"), else the double nearest to it. The saved forest is the same
// JSON as when it was written as ShortFloat text and parsed back.
Json ShortFloatJson(float value) {
  const std::string text = ShortFloat(value);
  if (text.find_first_of(".eEn") == std::string::npos) return Json(std::stoll(text));
  return Json(std::strtod(text.c_str(), nullptr));
}

// A threshold t with a <= t < b (a < b) of as few significant digits as possible, so that the
// saved forest is small and reads back bit-identically.
float SplitThreshold(float a, float b) {
  const double mid = 0.5 * (static_cast<double>(a) + static_cast<double>(b));
  char buffer[32];
  for (int digits = 2; digits <= 9; ++digits) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", digits, mid);
    const float t = std::strtof(buffer, nullptr);
    if (a <= t && t < b) return t;
  }
  return a;
}

// Class frequencies rounded to 1e-4 (then exactly what the JSON holds).
float RoundProbability(double p) { return static_cast<float>(std::round(p * 1e4) / 1e4); }

struct TreeBuilder {
  const std::vector<std::vector<float>>& x;
  const std::vector<int>& y;
  const std::vector<double>& class_weight;
  int num_classes;
  int features_per_split;
  const ForestOptions& options;
  Rng* rng;
  std::vector<RandomForest::Node>* nodes;
  std::vector<std::vector<float>>* leaves;

  std::vector<double> Counts(const std::vector<int>& indices) const {
    std::vector<double> counts(num_classes, 0.0);
    for (int i : indices) counts[y[i]] += class_weight[y[i]];
    return counts;
  }

  void MakeLeaf(int node, const std::vector<double>& counts) {
    const double total = std::accumulate(counts.begin(), counts.end(), 0.0);
    std::vector<float> p(num_classes, 0.0f);
    for (int c = 0; c < num_classes; ++c) {
      p[c] = total > 0 ? RoundProbability(counts[c] / total) : 0.0f;
    }
    (*nodes)[node].feature = -1;
    (*nodes)[node].leaf = static_cast<int>(leaves->size());
    leaves->push_back(std::move(p));
  }

  static double Gini(const std::vector<double>& counts, double total) {
    if (total <= 0) return 0.0;
    double sum = 0;
    for (double c : counts) sum += (c / total) * (c / total);
    return 1.0 - sum;
  }

  // Appends the subtree of `indices` in pre-order (the left child directly follows its parent).
  void Build(std::vector<int> indices, int depth) {
    const int node = static_cast<int>(nodes->size());
    nodes->emplace_back();
    const std::vector<double> counts = Counts(indices);
    const double total = std::accumulate(counts.begin(), counts.end(), 0.0);
    int classes_present = 0;
    for (double c : counts) classes_present += c > 0 ? 1 : 0;
    const int n = static_cast<int>(indices.size());
    if (depth >= options.max_depth || classes_present <= 1 || n < 2 * options.min_samples_leaf) {
      MakeLeaf(node, counts);
      return;
    }
    const int num_features = static_cast<int>(x[indices[0]].size());
    std::vector<int> features(num_features);
    std::iota(features.begin(), features.end(), 0);
    const int m = std::min(features_per_split, num_features);
    for (int k = 0; k < m; ++k)
      std::swap(features[k], features[rng->UniformInt(k, num_features - 1)]);

    const double parent = total * Gini(counts, total);
    double best_score = parent - 1e-12;
    int best_feature = -1;
    float best_threshold = 0;
    std::vector<std::pair<float, int>> order(n);
    std::vector<double> left(num_classes), right(num_classes);
    for (int k = 0; k < m; ++k) {
      const int f = features[k];
      for (int j = 0; j < n; ++j) order[j] = {x[indices[j]][f], y[indices[j]]};
      std::sort(order.begin(), order.end());
      if (order.front().first == order.back().first) continue;
      std::fill(left.begin(), left.end(), 0.0);
      right = counts;
      double left_total = 0;
      for (int j = 0; j + 1 < n; ++j) {
        const double w = class_weight[order[j].second];
        left[order[j].second] += w;
        right[order[j].second] -= w;
        left_total += w;
        if (order[j].first == order[j + 1].first) continue;
        if (j + 1 < options.min_samples_leaf || n - j - 1 < options.min_samples_leaf) continue;
        const double right_total = total - left_total;
        const double score =
            left_total * Gini(left, left_total) + right_total * Gini(right, right_total);
        if (score < best_score) {
          best_score = score;
          best_feature = f;
          best_threshold = SplitThreshold(order[j].first, order[j + 1].first);
        }
      }
    }
    if (best_feature < 0) {
      MakeLeaf(node, counts);
      return;
    }
    std::vector<int> left_indices, right_indices;
    for (int i : indices) {
      (x[i][best_feature] <= best_threshold ? left_indices : right_indices).push_back(i);
    }
    if (left_indices.empty() || right_indices.empty()) {
      MakeLeaf(node, counts);
      return;
    }
    indices.clear();
    indices.shrink_to_fit();
    (*nodes)[node].feature = best_feature;
    (*nodes)[node].threshold = best_threshold;
    (*nodes)[node].left = node + 1;
    Build(std::move(left_indices), depth + 1);
    (*nodes)[node].right = static_cast<int>(nodes->size());
    Build(std::move(right_indices), depth + 1);
  }
};

}  // namespace

void ForestOptions::Check() const {
  auto require = [](bool condition, const char* what) {
    if (!condition) throw InputError("forest options", what);
  };
  require(num_trees >= 1 && num_trees <= 10000, "num_trees must be in [1, 10000]");
  require(max_depth >= 1 && max_depth <= 64, "max_depth must be in [1, 64]");
  require(min_samples_leaf >= 1, "min_samples_leaf must be >= 1");
  require(features_per_split >= 0, "features_per_split must be >= 0");
  require(num_threads >= 1, "num_threads must be >= 1");
}

RandomForest RandomForest::Train(const std::vector<std::vector<float>>& features,
                                 const std::vector<int>& labels, int num_classes,
                                 const ForestOptions& options) {
  options.Check();
  CAOA_CHECK(!features.empty()) << "no training samples";
  CAOA_CHECK_EQ(features.size(), labels.size());
  CAOA_CHECK_GE(num_classes, 1);
  const int num_features = static_cast<int>(features[0].size());
  CAOA_CHECK_GT(num_features, 0);
  std::vector<int> class_count(num_classes, 0);
  for (size_t i = 0; i < features.size(); ++i) {
    CAOA_CHECK_EQ(static_cast<int>(features[i].size()), num_features);
    for (float v : features[i]) CAOA_CHECK(std::isfinite(v)) << "non-finite feature, sample " << i;
    CAOA_CHECK(labels[i] >= 0 && labels[i] < num_classes) << "label " << labels[i];
    ++class_count[labels[i]];
  }
  int present = 0;
  for (int c : class_count) present += c > 0 ? 1 : 0;
  std::vector<double> class_weight(num_classes, 1.0);
  if (options.balance_classes) {
    for (int c = 0; c < num_classes; ++c) {
      class_weight[c] = class_count[c] > 0
                            ? static_cast<double>(features.size()) / (present * class_count[c])
                            : 0.0;
    }
  }
  const int per_split = options.features_per_split > 0
                            ? options.features_per_split
                            : std::max(1, static_cast<int>(std::lround(std::sqrt(num_features))));
  RandomForest forest;
  forest.num_classes_ = num_classes;
  forest.num_features_ = num_features;
  forest.trees_.resize(options.num_trees);
  forest.leaf_probabilities_.resize(options.num_trees);
  const int n = static_cast<int>(features.size());
#pragma omp parallel for schedule(dynamic) num_threads(options.num_threads)
  for (int t = 0; t < options.num_trees; ++t) {
    Rng rng(DeriveSeed(options.seed, "caoa/segment/forest_tree", t));
    std::vector<int> bootstrap(n);
    for (int& i : bootstrap) i = rng.UniformInt(0, n - 1);
    TreeBuilder builder{features,
                        labels,
                        class_weight,
                        num_classes,
                        per_split,
                        options,
                        &rng,
                        &forest.trees_[t],
                        &forest.leaf_probabilities_[t]};
    builder.Build(std::move(bootstrap), 0);
  }
  return forest;
}

std::vector<float> RandomForest::PredictProbabilities(const std::vector<float>& x) const {
  CAOA_CHECK(!trees_.empty()) << "the forest is not trained";
  CAOA_CHECK_EQ(static_cast<int>(x.size()), num_features_);
  std::vector<double> sum(num_classes_, 0.0);
  for (size_t t = 0; t < trees_.size(); ++t) {
    const std::vector<Node>& nodes = trees_[t];
    int i = 0;
    while (nodes[i].feature >= 0)
      i = x[nodes[i].feature] <= nodes[i].threshold ? nodes[i].left : nodes[i].right;
    const std::vector<float>& p = leaf_probabilities_[t][nodes[i].leaf];
    for (int c = 0; c < num_classes_; ++c) sum[c] += p[c];
  }
  std::vector<float> out(num_classes_);
  double total = 0;
  for (double s : sum) total += s;
  for (int c = 0; c < num_classes_; ++c) {
    out[c] = total > 0 ? static_cast<float>(sum[c] / total) : 1.0f / num_classes_;
  }
  return out;
}

size_t RandomForest::num_nodes() const {
  size_t count = 0;
  for (const auto& tree : trees_) count += tree.size();
  return count;
}

// {"num_classes":K,"num_features":F,"trees":[{"feature":[..],"threshold":[..],"right":[..],
//  "leaves":[[c,p,c,p,..],..]},..]}: nodes in pre-order (left child = index + 1); for a leaf,
// feature -1, threshold 0 and right = its leaf index; leaves list their non-zero classes.
Json RandomForest::ToJson() const {
  Json trees = Json::array();
  for (size_t t = 0; t < trees_.size(); ++t) {
    Json feature = Json::array(), threshold = Json::array(), right = Json::array();
    for (const Node& node : trees_[t]) {
      feature.push_back(node.feature);
      threshold.push_back(node.feature >= 0 ? ShortFloatJson(node.threshold) : Json(0));
      right.push_back(node.feature >= 0 ? node.right : node.leaf);
    }
    Json leaves = Json::array();
    for (const std::vector<float>& probabilities : leaf_probabilities_[t]) {
      Json leaf = Json::array();
      for (int c = 0; c < num_classes_; ++c) {
        if (probabilities[c] == 0.0f) continue;
        leaf.push_back(c);
        leaf.push_back(ShortFloatJson(probabilities[c]));
      }
      leaves.push_back(std::move(leaf));
    }
    trees.push_back({{"feature", std::move(feature)},
                     {"threshold", std::move(threshold)},
                     {"right", std::move(right)},
                     {"leaves", std::move(leaves)}});
  }
  return {{"num_classes", num_classes_}, {"num_features", num_features_}, {"trees", trees}};
}

std::string RandomForest::ToJsonText() const { return ToJson().dump(); }

RandomForest RandomForest::FromJsonText(const std::string& text,
                                        const std::string& path_for_errors) {
  return FromJson(ParseJsonText(text, path_for_errors), path_for_errors);
}

RandomForest RandomForest::FromJson(const Json& json, const std::string& path_for_errors) {
  const std::string& path = path_for_errors;
  CAOA_CHECK_INPUT(json.is_object(), path, "forest: expected an object");
  RandomForest forest;
  const long long classes =
      RequireInteger(RequireField(json, "num_classes", path, "forest"), path, "forest.num_classes");
  const long long features = RequireInteger(RequireField(json, "num_features", path, "forest"),
                                            path, "forest.num_features");
  CAOA_CHECK_INPUT(classes >= 1 && classes <= 1000, path, "forest.num_classes out of range");
  CAOA_CHECK_INPUT(features >= 1 && features <= 100000, path, "forest.num_features out of range");
  forest.num_classes_ = static_cast<int>(classes);
  forest.num_features_ = static_cast<int>(features);
  const Json& trees = RequireField(json, "trees", path, "forest");
  CAOA_CHECK_INPUT(trees.is_array() && !trees.empty(), path,
                   "forest.trees: expected a non-empty array");
  for (size_t t = 0; t < trees.size(); ++t) {
    const std::string where = "forest.trees[" + std::to_string(t) + "]";
    const Json& tree = trees[t];
    CAOA_CHECK_INPUT(tree.is_object(), path, where << ": expected an object");
    const Json& feature = RequireField(tree, "feature", path, where);
    const Json& threshold = RequireField(tree, "threshold", path, where);
    const Json& right = RequireField(tree, "right", path, where);
    const Json& leaves = RequireField(tree, "leaves", path, where);
    CAOA_CHECK_INPUT(feature.is_array() && threshold.is_array() && right.is_array() &&
                         leaves.is_array() && !feature.empty() &&
                         feature.size() == threshold.size() && feature.size() == right.size(),
                     path, where << ": feature / threshold / right must be arrays of one length");
    std::vector<std::vector<float>> probabilities;
    for (size_t l = 0; l < leaves.size(); ++l) {
      const std::string leaf_where = where + ".leaves[" + std::to_string(l) + "]";
      const Json& leaf = leaves[l];
      CAOA_CHECK_INPUT(leaf.is_array() && leaf.size() % 2 == 0, path,
                       leaf_where << ": expected [class, probability, ...]");
      std::vector<float> p(forest.num_classes_, 0.0f);
      for (size_t k = 0; k < leaf.size(); k += 2) {
        const long long c = RequireInteger(leaf[k], path, leaf_where);
        const double v = RequireNumber(leaf[k + 1], path, leaf_where);
        CAOA_CHECK_INPUT(c >= 0 && c < classes && v >= 0 && v <= 1, path,
                         leaf_where << ": class or probability out of range");
        p[c] = static_cast<float>(v);
      }
      probabilities.push_back(std::move(p));
    }
    const int size = static_cast<int>(feature.size());
    std::vector<Node> nodes(size);
    for (int i = 0; i < size; ++i) {
      const std::string node_where = where + ".node[" + std::to_string(i) + "]";
      const long long f = RequireInteger(feature[i], path, node_where);
      const long long r = RequireInteger(right[i], path, node_where);
      const double th = RequireNumber(threshold[i], path, node_where);
      Node& node = nodes[i];
      if (f < 0) {
        CAOA_CHECK_INPUT(f == -1 && r >= 0 && r < static_cast<long long>(probabilities.size()),
                         path, node_where << ": leaf index out of range");
        node.leaf = static_cast<int>(r);
      } else {
        CAOA_CHECK_INPUT(f < features, path, node_where << ": feature index out of range");
        CAOA_CHECK_INPUT(i + 1 < size && r > i + 1 && r < size, path,
                         node_where << ": child index out of range");
        node.feature = static_cast<int>(f);
        node.threshold = static_cast<float>(th);
        node.left = i + 1;
        node.right = static_cast<int>(r);
      }
    }
    forest.trees_.push_back(std::move(nodes));
    forest.leaf_probabilities_.push_back(std::move(probabilities));
  }
  return forest;
}

}  // namespace caoa
