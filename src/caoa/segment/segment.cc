#include "caoa/segment/segment.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <type_traits>
#include <unordered_map>

#include "caoa/geometry/knn.h"
#include "caoa/io/json.h"
#include "caoa/segment/features.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

constexpr const char* kFormat = "caoa-instance-segmenter";
constexpr int kFormatVersion = 1;

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int Find(int i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

// Calls visit(name, field) for every option (the model file's "options" object).
template <typename Options, typename Visit>
void VisitOptions(Options& o, Visit visit) {
  auto& s = o.structure;
  visit("plane_distance_m", s.plane_distance_m);
  visit("margin_m", s.margin_m);
  visit("max_floor_tilt_deg", s.max_floor_tilt_deg);
  visit("max_wall_tilt_deg", s.max_wall_tilt_deg);
  visit("normal_tolerance_deg", s.normal_tolerance_deg);
  visit("ransac_iterations", s.ransac_iterations);
  visit("ransac_sample_points", s.ransac_sample_points);
  visit("max_horizontal_planes", s.max_horizontal_planes);
  visit("max_vertical_planes", s.max_vertical_planes);
  visit("min_plane_points", s.min_plane_points);
  visit("floor_min_share", s.floor_min_share);
  visit("min_wall_height_m", s.min_wall_height_m);
  visit("min_wall_points", s.min_wall_points);
  visit("min_wall_bin_height_m", s.min_wall_bin_height_m);
  visit("max_wall_gap_m", s.max_wall_gap_m);
  visit("max_behind_share", s.max_behind_share);
  visit("min_room_depth_m", s.min_room_depth_m);
  visit("wall_end_trim_m", s.wall_end_trim_m);
  visit("min_ceiling_height_m", s.min_ceiling_height_m);
  visit("min_ceiling_points", s.min_ceiling_points);
  visit("structure_seed", s.seed);
  visit("normal_neighbors", o.normal_neighbors);
  visit("cluster_radius_m", o.cluster_radius_m);
  visit("min_cluster_points", o.min_cluster_points);
  visit("use_over_segmentation", o.use_over_segmentation);
  visit("segment_structure_share", o.segment_structure_share);
  visit("merge_stacked", o.merge_stacked);
  visit("stack_gap_m", o.stack_gap_m);
  visit("stack_covered_share", o.stack_covered_share);
  visit("split_supported", o.split_supported);
  visit("split_band_m", o.split.band_m);
  visit("split_min_support_height_m", o.split.min_support_height_m);
  visit("split_max_supports", o.split.max_supports);
  visit("split_min_upper_points", o.split.min_upper_points);
  visit("split_cluster_radius_m", o.split.cluster_radius_m);
  visit("split_threshold", o.split_threshold);
  visit("absorb_fragments", o.absorb_fragments);
  visit("absorb_below_gap_m", o.absorb_below_gap_m);
  visit("absorb_below_margin_m", o.absorb_below_margin_m);
  visit("absorb_radius_m", o.absorb_radius_m);
  visit("absorb_margin_m", o.absorb_margin_m);
}

Json OptionsToJson(const SegmenterOptions& options) {
  Json json = Json::object();
  SegmenterOptions copy = options;
  VisitOptions(copy, [&json](const char* name, auto& field) { json[name] = field; });
  return json;
}

SegmenterOptions OptionsFromJson(const Json& json, const std::string& path) {
  CAOA_CHECK_INPUT(json.is_object(), path, "options: expected an object");
  SegmenterOptions options;
  VisitOptions(options, [&](const char* name, auto& field) {
    using T = std::decay_t<decltype(field)>;
    const std::string where = std::string("options.") + name;
    const Json& value = RequireField(json, name, path, "options");
    if constexpr (std::is_same_v<T, bool>) {
      CAOA_CHECK_INPUT(value.is_boolean(), path, where << ": expected true or false");
      field = value.get<bool>();
    } else if constexpr (std::is_same_v<T, uint64_t>) {
      CAOA_CHECK_INPUT(value.is_number_unsigned(), path, where << ": expected an unsigned integer");
      field = value.get<uint64_t>();
    } else if constexpr (std::is_integral_v<T>) {
      const long long v = RequireInteger(value, path, where);
      CAOA_CHECK_INPUT(v >= -(1ll << 31) && v < (1ll << 31), path, where << ": out of range");
      field = static_cast<T>(v);
    } else {
      field = RequireNumber(value, path, where);
    }
  });
  try {
    options.Check();
  } catch (const InputError& error) {
    throw InputError(path, "options: " + error.reason());
  }
  return options;
}

// XY cell key of a point on a `cell`-sized grid.
int64_t CellKey(const Vector3f& p, double cell) {
  const int64_t x = static_cast<int64_t>(std::floor(p.x() / cell));
  const int64_t y = static_cast<int64_t>(std::floor(p.y() / cell));
  // Shifted as unsigned: a left shift of a negative signed value is undefined behaviour in C++17
  // (UBSan: "left shift of negative value"); the bits are those g++ gave the signed shift.
  return static_cast<int64_t>((static_cast<uint64_t>(x) << 32) ^
                              (static_cast<uint64_t>(y) & 0xffffffffull));
}

// Merges a cluster B into a cluster A when B lies under A: B's top is lower than A's, and most
// of B's top points (within 5 cm of B's top) have points of A above them within `gap` (same or
// neighbouring 5 cm XY cell): the legs and pedestals of a table or desk, whose connection to the
// top (the unobserved underside) is missing from the scan. Clusters keep ascending vertices and
// are ordered by their smallest vertex.
std::vector<std::vector<int>> MergeStackedClusters(const Points& points,
                                                   const StructureResult& structure,
                                                   std::vector<std::vector<int>> clusters,
                                                   double gap, double covered_share) {
  constexpr double kCell = 0.05;
  constexpr size_t kMinPoints = 10;  // Smaller pieces (noise) take no part.
  const int num = static_cast<int>(clusters.size());
  if (num < 2) return clusters;
  struct Geometry {
    double top = -1e30, bottom = 1e30;
    Eigen::Vector2f xy_min = Eigen::Vector2f::Constant(1e30f);
    Eigen::Vector2f xy_max = Eigen::Vector2f::Constant(-1e30f);
    std::unordered_map<int64_t, std::vector<float>> heights;  // Per XY cell.
  };
  std::vector<Geometry> geometry(num);
  for (int c = 0; c < num; ++c) {
    Geometry& g = geometry[c];
    for (int v : clusters[c]) {
      const float h = static_cast<float>(structure.HeightAboveFloor(points[v]));
      g.top = std::max<double>(g.top, h);
      g.bottom = std::min<double>(g.bottom, h);
      g.xy_min = g.xy_min.cwiseMin(points[v].head<2>());
      g.xy_max = g.xy_max.cwiseMax(points[v].head<2>());
      g.heights[CellKey(points[v], kCell)].push_back(h);
    }
  }
  // Whether cluster a may cover b from above (boxes overlapping in XY, a reaching above b's top
  // and starting at most `gap` above it): skips the cell test for most pairs.
  auto may_cover = [&](int a, int b) {
    const Geometry& ga = geometry[a];
    const Geometry& gb = geometry[b];
    const float d = static_cast<float>(2 * kCell);
    return a != b && clusters[a].size() >= kMinPoints && clusters[b].size() >= kMinPoints &&
           gb.top < ga.top - 0.05 && ga.bottom <= gb.top + gap &&
           (ga.xy_min.array() <= gb.xy_max.array() + d).all() &&
           (gb.xy_min.array() <= ga.xy_max.array() + d).all();
  };
  UnionFind sets(num);
  for (int b = 0; b < num; ++b) {
    bool any = false;
    for (int a = 0; a < num && !any; ++a) any = may_cover(a, b);
    if (!any) continue;
    std::vector<std::pair<Vector3f, double>> top_points;
    for (int v : clusters[b]) {
      const double h = structure.HeightAboveFloor(points[v]);
      if (h >= geometry[b].top - 0.05) top_points.emplace_back(points[v], h);
    }
    int best = -1;
    double best_share = covered_share;
    for (int a = 0; a < num; ++a) {
      if (!may_cover(a, b)) continue;
      int covered = 0;
      for (const auto& [p, h] : top_points) {
        bool found = false;
        for (int dx = -1; dx <= 1 && !found; ++dx) {
          for (int dy = -1; dy <= 1 && !found; ++dy) {
            const Vector3f q = p + Vector3f(dx * kCell, dy * kCell, 0.0f);
            const auto it = geometry[a].heights.find(CellKey(q, kCell));
            if (it == geometry[a].heights.end()) continue;
            for (float ha : it->second) {
              if (ha > h && ha <= h + gap) {
                found = true;
                break;
              }
            }
          }
        }
        covered += found ? 1 : 0;
      }
      const double share = static_cast<double>(covered) / top_points.size();
      if (share >= best_share) {
        best_share = share;
        best = a;
      }
    }
    if (best >= 0) sets.Union(best, b);
  }
  std::vector<std::vector<int>> merged;
  std::vector<int> index_of_root(num, -1);
  for (int c = 0; c < num; ++c) {
    const int root = sets.Find(c);
    if (index_of_root[root] < 0) {
      index_of_root[root] = static_cast<int>(merged.size());
      merged.emplace_back();
    }
    std::vector<int>& target = merged[index_of_root[root]];
    target.insert(target.end(), clusters[c].begin(), clusters[c].end());
  }
  for (std::vector<int>& cluster : merged) std::sort(cluster.begin(), cluster.end());
  std::sort(merged.begin(), merged.end(),
            [](const std::vector<int>& x, const std::vector<int>& y) { return x[0] < y[0]; });
  return merged;
}

}  // namespace

std::vector<SegmentedInstance> AbsorbFragments(const Points& points,
                                               std::vector<SegmentedInstance> instances,
                                               const SegmenterOptions& options) {
  const auto gather = [&points](const std::vector<int>& vertices) {
    Points gathered;
    gathered.reserve(vertices.size());
    for (int v : vertices) gathered.push_back(points[v]);
    return gathered;
  };
  // Whether the footprint of `outer` grown by `margin` holds that of `inner`.
  const auto footprint_holds = [](const Aabb& outer, const Aabb& inner, double margin) {
    return inner.min.x() >= outer.min.x() - margin && inner.min.y() >= outer.min.y() - margin &&
           inner.max.x() <= outer.max.x() + margin && inner.max.y() <= outer.max.y() + margin;
  };
  std::vector<Aabb> boxes;
  for (const SegmentedInstance& instance : instances) {
    Aabb box;
    for (int v : instance.vertices) box.Extend(points[v]);
    boxes.push_back(box);
  }
  std::map<size_t, std::unique_ptr<KdTree>> trees;  // Object clusters' points, built on demand.
  std::vector<int> absorbed_into(instances.size(), -1);
  for (size_t f = 0; f < instances.size(); ++f) {
    if (!instances[f].synset.empty() || instances[f].vertices.empty()) continue;
    const Aabb& fragment = boxes[f];
    const Points fragment_points = gather(instances[f].vertices);
    int best = -1;
    double best_distance = std::numeric_limits<double>::infinity();
    for (size_t o = 0; o < instances.size(); ++o) {
      if (instances[o].synset.empty() ||
          instances[o].vertices.size() < instances[f].vertices.size()) {
        continue;
      }
      const Aabb& object = boxes[o];
      const double gap = object.min.z() - fragment.max.z();
      if (gap >= -0.02 && gap <= options.absorb_below_gap_m &&
          footprint_holds(object, fragment, options.absorb_below_margin_m)) {
        if (gap < best_distance) {
          best_distance = std::max(gap, 0.0);
          best = static_cast<int>(o);
        }
        continue;
      }
      if (!footprint_holds(object, fragment, options.absorb_margin_m) ||
          fragment.max.z() > object.max.z() + options.absorb_margin_m) {
        continue;
      }
      auto& tree = trees[o];
      if (!tree) tree = std::make_unique<KdTree>(gather(instances[o].vertices));
      std::vector<float> squared;
      tree->NearestAllWithin(fragment_points, static_cast<float>(options.absorb_radius_m), nullptr,
                             &squared);
      const float closest = *std::min_element(squared.begin(), squared.end());
      const double distance = std::sqrt(static_cast<double>(closest));
      if (distance < best_distance) {  // Infinite when no point is within the radius.
        best_distance = distance;
        best = static_cast<int>(o);
      }
    }
    absorbed_into[f] = best;
  }
  std::vector<SegmentedInstance> kept;
  for (size_t i = 0; i < instances.size(); ++i) {
    if (absorbed_into[i] >= 0) continue;
    SegmentedInstance instance = std::move(instances[i]);
    for (size_t f = 0; f < absorbed_into.size(); ++f) {
      if (absorbed_into[f] != static_cast<int>(i)) continue;
      instance.vertices.insert(instance.vertices.end(), instances[f].vertices.begin(),
                               instances[f].vertices.end());
    }
    std::sort(instance.vertices.begin(), instance.vertices.end());
    kept.push_back(std::move(instance));
  }
  std::sort(kept.begin(), kept.end(), [](const SegmentedInstance& a, const SegmentedInstance& b) {
    return a.vertices.front() < b.vertices.front();
  });
  return kept;
}

void SegmenterOptions::Check() const {
  structure.Check();
  split.Check();
  if (!(split_threshold > 0 && split_threshold <= 1)) {
    throw InputError("segmenter options", "split_threshold must be in (0, 1]");
  }
  auto require = [](bool condition, const char* what) {
    if (!condition) throw InputError("segmenter options", what);
  };
  require(normal_neighbors >= 3 && normal_neighbors <= 256, "normal_neighbors must be in [3, 256]");
  require(cluster_radius_m > 0 && cluster_radius_m <= 1.0, "cluster_radius_m must be in (0, 1]");
  require(min_cluster_points >= 1, "min_cluster_points must be >= 1");
  require(stack_gap_m > 0 && stack_gap_m <= 1.0, "stack_gap_m must be in (0, 1]");
  require(stack_covered_share > 0 && stack_covered_share <= 1,
          "stack_covered_share must be in (0, 1]");
  require(segment_structure_share > 0 && segment_structure_share <= 1,
          "segment_structure_share must be in (0, 1]");
  for (const double distance :
       {absorb_below_gap_m, absorb_below_margin_m, absorb_radius_m, absorb_margin_m}) {
    require(distance >= 0 && distance <= 1.0, "absorb distances must be in [0, 1] m");
  }
}

ClusterProposals ProposeClusters(const Points& scan_vertices, const Segmentation* over_segmentation,
                                 const SegmenterOptions& options) {
  options.Check();
  const int n = static_cast<int>(scan_vertices.size());
  const Segmentation* segmentation = options.use_over_segmentation ? over_segmentation : nullptr;
  if (segmentation != nullptr) {
    CAOA_CHECK_INPUT(segmentation->seg_indices.size() == scan_vertices.size(),
                     segmentation->scene_id + " over-segmentation",
                     segmentation->seg_indices.size() << " segment ids for " << n << " vertices");
  }
  ClusterProposals proposals;
  proposals.normals = EstimateNormals(scan_vertices, options.normal_neighbors);
  proposals.structure = RemoveStructure(scan_vertices, proposals.normals, options.structure);
  std::vector<bool> keep(n);
  for (int i = 0; i < n; ++i) keep[i] = proposals.structure.point_class[i] == PointClass::kObject;

  // Segments: dense ids, and those lying mostly on the structure dropped.
  std::vector<int> segment(n, -1);
  if (segmentation != nullptr) {
    std::unordered_map<int, int> dense;
    std::vector<int> total, structure;
    for (int i = 0; i < n; ++i) {
      const auto [it, inserted] =
          dense.emplace(segmentation->seg_indices[i], static_cast<int>(total.size()));
      if (inserted) {
        total.push_back(0);
        structure.push_back(0);
      }
      segment[i] = it->second;
      ++total[segment[i]];
      structure[segment[i]] += keep[i] ? 0 : 1;
    }
    for (int i = 0; i < n; ++i) {
      const int s = segment[i];
      if (structure[s] > options.segment_structure_share * total[s]) keep[i] = false;
    }
  }

  std::vector<int> object;
  for (int i = 0; i < n; ++i) {
    if (keep[i]) object.push_back(i);
  }
  const int m = static_cast<int>(object.size());
  if (m == 0) return proposals;
  Points object_points(m);
  for (int k = 0; k < m; ++k) object_points[k] = scan_vertices[object[k]];
  const KdTree tree(object_points);
  UnionFind sets(m);
  const float radius = static_cast<float>(options.cluster_radius_m);
  for (int k = 0; k < m; ++k) {
    for (int j : tree.WithinRadius(object_points[k], radius)) {
      if (j > k) sets.Union(k, j);
    }
  }
  if (segmentation != nullptr) {
    std::unordered_map<int, int> first_of_segment;
    for (int k = 0; k < m; ++k) {
      const auto [it, inserted] = first_of_segment.emplace(segment[object[k]], k);
      if (!inserted) sets.Union(it->second, k);
    }
  }
  std::vector<int> cluster_of_root(m, -1);
  std::vector<std::vector<int>> clusters;
  for (int k = 0; k < m; ++k) {
    const int root = sets.Find(k);
    if (cluster_of_root[root] < 0) {
      cluster_of_root[root] = static_cast<int>(clusters.size());
      clusters.emplace_back();
    }
    clusters[cluster_of_root[root]].push_back(object[k]);
  }
  if (options.merge_stacked) {
    clusters = MergeStackedClusters(scan_vertices, proposals.structure, std::move(clusters),
                                    options.stack_gap_m, options.stack_covered_share);
  }
  for (std::vector<int>& cluster : clusters) {
    if (static_cast<int>(cluster.size()) >= options.min_cluster_points) {
      proposals.clusters.push_back(std::move(cluster));
    }
  }
  return proposals;
}

std::vector<std::vector<int>> SplitSupportedObjects(const Points& scan_vertices,
                                                    const ClusterProposals& proposals,
                                                    const RandomForest& split_forest,
                                                    const SegmenterOptions& options) {
  CAOA_CHECK_EQ(split_forest.num_classes(), 2);
  std::vector<std::vector<int>> out;
  for (const std::vector<int>& cluster : proposals.clusters) {
    const std::vector<SupportSplitCandidate> candidates = FindSupportSplits(
        scan_vertices, proposals.normals, proposals.structure, cluster, options.split);
    std::vector<int> taken;  // Ascending: vertices split off so far.
    for (const SupportSplitCandidate& candidate : candidates) {
      std::vector<int> overlap;
      std::set_intersection(candidate.upper.begin(), candidate.upper.end(), taken.begin(),
                            taken.end(), std::back_inserter(overlap));
      if (!overlap.empty()) continue;
      if (split_forest.PredictProbabilities(candidate.features)[1] < options.split_threshold) {
        continue;
      }
      out.push_back(candidate.upper);
      std::vector<int> merged;
      std::merge(taken.begin(), taken.end(), candidate.upper.begin(), candidate.upper.end(),
                 std::back_inserter(merged));
      taken = std::move(merged);
    }
    std::vector<int> rest;
    std::set_difference(cluster.begin(), cluster.end(), taken.begin(), taken.end(),
                        std::back_inserter(rest));
    out.push_back(std::move(rest));
  }
  out.erase(std::remove_if(out.begin(), out.end(),
                           [&options](const std::vector<int>& c) {
                             return static_cast<int>(c.size()) < options.min_cluster_points;
                           }),
            out.end());
  std::sort(out.begin(), out.end(),
            [](const std::vector<int>& x, const std::vector<int>& y) { return x[0] < y[0]; });
  return out;
}

InstanceSegmenter::InstanceSegmenter(SegmenterOptions options, std::vector<std::string> classes,
                                     RandomForest forest, RandomForest split_forest)
    : options_(std::move(options)),
      classes_(std::move(classes)),
      forest_(std::move(forest)),
      split_forest_(std::move(split_forest)) {
  options_.Check();
  CAOA_CHECK(!classes_.empty() && classes_[0].empty()) << "classes[0] must be \"\" (none)";
  CAOA_CHECK_EQ(forest_.num_classes(), static_cast<int>(classes_.size()));
  CAOA_CHECK_EQ(forest_.num_features(), static_cast<int>(ClusterFeatureNames().size()));
  if (!split_forest_.empty()) {
    CAOA_CHECK_EQ(split_forest_.num_classes(), 2);
    CAOA_CHECK_EQ(split_forest_.num_features(),
                  static_cast<int>(SupportSplitFeatureNames().size()));
  }
}

std::vector<float> InstanceSegmenter::Classify(const Points& scan_vertices,
                                               const ClusterProposals& proposals,
                                               const std::vector<int>& cluster) const {
  return forest_.PredictProbabilities(
      ClusterFeatures(scan_vertices, proposals.normals, cluster, proposals.structure));
}

std::vector<SegmentedInstance> InstanceSegmenter::Segment(
    const Points& scan_vertices, const Segmentation* over_segmentation) const {
  ClusterProposals proposals = ProposeClusters(scan_vertices, over_segmentation, options_);
  if (options_.split_supported && !split_forest_.empty()) {
    proposals.clusters = SplitSupportedObjects(scan_vertices, proposals, split_forest_, options_);
  }
  std::vector<SegmentedInstance> out;
  out.reserve(proposals.clusters.size());
  for (const std::vector<int>& cluster : proposals.clusters) {
    const std::vector<float> p = Classify(scan_vertices, proposals, cluster);
    const int best = static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
    SegmentedInstance instance;
    instance.vertices = cluster;
    instance.synset = classes_[best];
    instance.confidence = p[best];
    for (size_t c = 0; c < p.size(); ++c) {
      if (!classes_[c].empty()) instance.ranked_synsets.emplace_back(classes_[c], p[c]);
    }
    std::stable_sort(instance.ranked_synsets.begin(), instance.ranked_synsets.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    out.push_back(std::move(instance));
  }
  if (options_.absorb_fragments) {
    out = AbsorbFragments(scan_vertices, std::move(out), options_);
  }
  return out;
}

void InstanceSegmenter::Save(const std::string& path) const {
  Json json = {{"format", kFormat},
               {"version", kFormatVersion},
               {"options", OptionsToJson(options_)},
               {"classes", classes_},
               {"feature_names", ClusterFeatureNames()}};
  json["forest"] = forest_.ToJson();
  json["split_feature_names"] = SupportSplitFeatureNames();
  json["split_forest"] =
      split_forest_.empty() ? Json(nullptr) : split_forest_.ToJson();
  WriteFileAtomic(path, json.dump() + "\n");
}

InstanceSegmenter InstanceSegmenter::Load(const std::string& path) {
  CAOA_CHECK_INPUT(FileExists(path), path, "segmenter model not found");
  const Json json = ReadJsonFile(path, 256ull << 20);
  CAOA_CHECK_INPUT(json.is_object(), path, "expected a JSON object");
  const std::string format =
      RequireString(RequireField(json, "format", path, "root"), path, "root.format");
  CAOA_CHECK_INPUT(format == kFormat, path,
                   "root.format: '" << format << "' is not '" << kFormat << "'");
  const long long version =
      RequireInteger(RequireField(json, "version", path, "root"), path, "root.version");
  CAOA_CHECK_INPUT(version == kFormatVersion, path,
                   "root.version: " << version << " (this build reads " << kFormatVersion << ")");
  SegmenterOptions options = OptionsFromJson(RequireField(json, "options", path, "root"), path);
  const Json& classes_json = RequireField(json, "classes", path, "root");
  CAOA_CHECK_INPUT(classes_json.is_array() && !classes_json.empty(), path,
                   "root.classes: expected a non-empty array");
  std::vector<std::string> classes;
  for (size_t i = 0; i < classes_json.size(); ++i) {
    classes.push_back(
        RequireString(classes_json[i], path, "root.classes[" + std::to_string(i) + "]"));
  }
  CAOA_CHECK_INPUT(classes[0].empty(), path, "root.classes[0] must be \"\" (none)");
  const Json& names = RequireField(json, "feature_names", path, "root");
  std::vector<std::string> feature_names;
  CAOA_CHECK_INPUT(names.is_array(), path, "root.feature_names: expected an array");
  for (size_t i = 0; i < names.size(); ++i) {
    feature_names.push_back(
        RequireString(names[i], path, "root.feature_names[" + std::to_string(i) + "]"));
  }
  CAOA_CHECK_INPUT(feature_names == ClusterFeatureNames(), path,
                   "root.feature_names differ from this build's " << ClusterFeatureNames().size()
                                                                  << " features");
  RandomForest forest =
      RandomForest::FromJson(RequireField(json, "forest", path, "root"), path);
  CAOA_CHECK_INPUT(
      forest.num_classes() == static_cast<int>(classes.size()), path,
      "forest.num_classes " << forest.num_classes() << " but " << classes.size() << " classes");
  CAOA_CHECK_INPUT(forest.num_features() == static_cast<int>(feature_names.size()), path,
                   "forest.num_features " << forest.num_features() << " but "
                                          << feature_names.size() << " feature names");
  const Json& split_names = RequireField(json, "split_feature_names", path, "root");
  CAOA_CHECK_INPUT(split_names.is_array() && split_names == Json(SupportSplitFeatureNames()), path,
                   "root.split_feature_names differ from this build's "
                       << SupportSplitFeatureNames().size() << " split features");
  const Json& split_json = RequireField(json, "split_forest", path, "root");
  RandomForest split_forest;
  if (!split_json.is_null()) {
    split_forest = RandomForest::FromJson(split_json, path);
    CAOA_CHECK_INPUT(
        split_forest.num_classes() == 2 &&
            split_forest.num_features() == static_cast<int>(SupportSplitFeatureNames().size()),
        path,
        "split_forest: expected 2 classes and " << SupportSplitFeatureNames().size()
                                                << " features");
  }
  return InstanceSegmenter(std::move(options), std::move(classes), std::move(forest),
                           std::move(split_forest));
}

int Nyu40IdOfSynset(const std::string& synset) {
  static const std::map<std::string, int> kIds = {
      {"02933112", 3},   // cabinet
      {"02818832", 4},   // bed
      {"03001627", 5},   // chair
      {"04256520", 6},   // sofa
      {"04379243", 7},   // table
      {"02871439", 10},  // bookshelf
      {"02808440", 36},  // bathtub
  };
  const auto it = kIds.find(synset);
  return it == kIds.end() ? 39 : it->second;
}

std::vector<PredictedInstance> ToPredictedInstances(const std::vector<SegmentedInstance>& instances,
                                                    const std::string& scene_id) {
  std::vector<PredictedInstance> out;
  for (const SegmentedInstance& instance : instances) {
    if (instance.synset.empty()) continue;
    PredictedInstance p;
    p.mask_file = "pred_mask/" + scene_id + "_" + std::to_string(out.size()) + ".txt";
    p.label_id = Nyu40IdOfSynset(instance.synset);
    p.confidence = instance.confidence;
    p.vertices = instance.vertices;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace caoa
