#include "caoa/segnet/learned_segmenter.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "caoa/nn/tensor_util.h"
#include "caoa/segnet/learned_internal.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace segnet {
namespace {

torch::nn::Sequential Mlp(const std::vector<int>& widths, bool last_relu) {
  torch::nn::Sequential mlp;
  for (size_t k = 0; k + 1 < widths.size(); ++k) {
    mlp->push_back(torch::nn::Linear(widths[k], widths[k + 1]));
    if (k + 2 < widths.size() || last_relu) mlp->push_back(torch::nn::ReLU());
  }
  return mlp;
}

std::string JoinClasses(const std::vector<std::string>& classes) {
  std::string joined;
  for (size_t k = 0; k < classes.size(); ++k) joined += (k ? "," : "") + classes[k];
  return joined;
}

std::vector<std::string> SplitClasses(const std::string& joined) {
  std::vector<std::string> classes;
  std::string current;
  for (char c : joined) {
    if (c == ',') {
      classes.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  classes.push_back(current);
  return classes;
}

}  // namespace

SegmenterNetImpl::SegmenterNetImpl(int point_width, int hidden_width, int num_classes) {
  point_mlp = register_module("point_mlp", Mlp({kPointFeatures, 64, point_width}, true));
  embed_mlp = register_module(
      "embed_mlp", Mlp({point_width + kClusterFeatures, point_width, point_width}, true));
  affinity_mlp = register_module(
      "affinity_mlp", Mlp({2 * point_width + kPairFeatures, hidden_width, hidden_width, 1}, false));
  class_mlp = register_module("class_mlp", Mlp({point_width, hidden_width, num_classes}, false));
}

torch::Tensor SegmenterNetImpl::Embed(const torch::Tensor& points,
                                      const torch::Tensor& descriptors) {
  const torch::Tensor pooled = std::get<0>(point_mlp->forward(points).max(1));
  return embed_mlp->forward(torch::cat({pooled, descriptors}, 1));
}

torch::Tensor SegmenterNetImpl::Affinity(const torch::Tensor& a, const torch::Tensor& b,
                                         const torch::Tensor& pair) {
  return affinity_mlp->forward(torch::cat({a + b, (a - b).abs(), pair}, 1)).squeeze(1);
}

torch::Tensor SegmenterNetImpl::Classify(const torch::Tensor& embeddings) {
  return class_mlp->forward(embeddings);
}

std::pair<torch::Tensor, torch::Tensor> ClusterInputs(const SegmentGraph& graph,
                                                      const std::vector<const Cluster*>& clusters,
                                                      int points_per_cluster) {
  const int64_t b = static_cast<int64_t>(clusters.size());
  const int n = points_per_cluster;
  torch::Tensor points = torch::zeros({b, n, kPointFeatures});
  torch::Tensor descriptors = torch::zeros({b, kClusterFeatures});
  float* p = points.data_ptr<float>();
  float* d = descriptors.data_ptr<float>();
  for (int64_t c = 0; c < b; ++c) {
    const Cluster& cluster = *clusters[c];
    const ClusterStats& s = cluster.stats;
    const Eigen::Vector3d centroid = s.Centroid();
    // Systematic sampling: sample point j of segment k stands for count_k / m_k vertices.
    double total = 0.0;
    for (int seg : cluster.segments) total += static_cast<double>(graph.stats[seg].count);
    const double step = total / n;
    double next = 0.5 * step, cumulative = 0.0;
    int filled = 0;
    for (int seg : cluster.segments) {
      const auto& positions = graph.sample_position[seg];
      const double weight = static_cast<double>(graph.stats[seg].count) / positions.size();
      for (size_t j = 0; j < positions.size() && filled < n; ++j) {
        cumulative += weight;
        while (next < cumulative && filled < n) {
          float* row = p + (c * n + filled) * kPointFeatures;
          const Vector3f offset = positions[j] - centroid.cast<float>();
          const Vector3f& normal = graph.sample_normal[seg][j];
          const Vector3f& color = graph.sample_color[seg][j];
          row[0] = offset.x();
          row[1] = offset.y();
          row[2] = offset.z();
          row[3] = positions[j].z() - graph.floor_z;
          row[4] = normal.x();
          row[5] = normal.y();
          row[6] = normal.z();
          row[7] = color.x() - 0.5f;
          row[8] = color.y() - 0.5f;
          row[9] = color.z() - 0.5f;
          ++filled;
          next += step;
        }
      }
    }
    // Rounding may leave the last rows: repeat the first (max pooling ignores repeats).
    for (int k = filled; k < n && filled > 0; ++k) {
      std::copy(p + c * n * kPointFeatures, p + (c * n + 1) * kPointFeatures,
                p + (c * n + k) * kPointFeatures);
    }
    const Vector3f extent = s.box.Extent();
    const Eigen::Vector3d color = s.MeanColor();
    float* row = d + c * kClusterFeatures;
    row[0] = static_cast<float>(std::log1p(static_cast<double>(s.count)) / 8.0);
    row[1] = extent.x();
    row[2] = extent.y();
    row[3] = extent.z();
    row[4] = static_cast<float>(centroid.z()) - graph.floor_z;
    row[5] = s.box.min.z() - graph.floor_z;
    row[6] = s.box.max.z() - graph.floor_z;
    row[7] = static_cast<float>(color.x()) - 0.5f;
    row[8] = static_cast<float>(color.y()) - 0.5f;
    row[9] = static_cast<float>(color.z()) - 0.5f;
    row[10] = static_cast<float>(s.sum_abs_normal_z / std::max<int64_t>(s.count, 1));
    row[11] = std::max(extent.x(), extent.y());
    row[12] = std::min(extent.x(), extent.y());
  }
  return {points, descriptors};
}

void PairFeatures(const SegmentGraph& graph, const ClusterStats& a, const ClusterStats& b,
                  int contact, float* out) {
  (void)graph;
  const Eigen::Vector3d ca = a.Centroid(), cb = b.Centroid();
  const Eigen::Vector3d delta = ca - cb;
  const Vector3f gap = (a.box.min - b.box.max).cwiseMax(b.box.min - a.box.max).cwiseMax(0.0f);
  const double za0 = a.box.min.z(), za1 = a.box.max.z(), zb0 = b.box.min.z(), zb1 = b.box.max.z();
  const double inter = std::max(0.0, std::min(za1, zb1) - std::max(za0, zb0));
  const double uni = std::max(za1, zb1) - std::min(za0, zb0);
  const double na = static_cast<double>(std::max<int64_t>(a.count, 1)),
               nb = static_cast<double>(std::max<int64_t>(b.count, 1));
  Aabb joint = a.box;
  joint.Extend(b.box);
  const Vector3f joint_extent = joint.Extent();
  out[0] = static_cast<float>(delta.norm());
  out[1] = static_cast<float>(delta.head<2>().norm());
  out[2] = static_cast<float>(std::abs(delta.z()));
  out[3] = gap.norm();
  out[4] = static_cast<float>(std::log1p(static_cast<double>(contact)) / 4.0);
  out[5] = static_cast<float>(contact / std::sqrt(std::min(na, nb)));
  out[6] = static_cast<float>((a.MeanColor() - b.MeanColor()).norm());
  out[7] = static_cast<float>(std::abs(a.sum_abs_normal_z / na - b.sum_abs_normal_z / nb));
  out[8] = static_cast<float>(uni > 0 ? inter / uni : 1.0);
  out[9] = static_cast<float>(std::abs(std::log(na / nb)) / 4.0);
  out[10] = joint_extent.x();
  out[11] = joint_extent.y();
  out[12] = joint_extent.z();
}

NetworkOptionValues OptionValues(const LearnedSegmenterOptions& o) {
  NetworkOptionValues v;
  v.ints["points_per_cluster"] = o.points_per_cluster;
  v.ints["point_width"] = o.point_width;
  v.ints["hidden_width"] = o.hidden_width;
  v.ints["max_rounds"] = o.max_rounds;
  v.ints["min_instance_points"] = o.min_instance_points;
  v.ints["mesh_min_vertices"] = o.graph.mesh_min_vertices;
  v.ints["samples_per_segment"] = o.graph.samples_per_segment;
  v.ints["knn_neighbors"] = o.graph.knn.neighbors;
  v.ints["knn_normal_neighbors"] = o.graph.knn.normal_neighbors;
  v.ints["knn_min_vertices"] = o.graph.knn.min_vertices;
  v.doubles["merge_threshold"] = o.merge_threshold;
  v.doubles["mesh_k_threshold"] = o.graph.mesh_k_threshold;
  v.doubles["knn_max_edge_m"] = o.graph.knn.max_edge_m;
  v.doubles["knn_k_threshold"] = o.graph.knn.k_threshold;
  v.strings["classes"] = JoinClasses(o.classes);
  v.strings["segments"] = SegmentSourceName(o.graph.source);
  return v;
}

LearnedSegmenterOptions OptionsFromValues(const NetworkOptionValues& v, const std::string& path) {
  LearnedSegmenterOptions o;
  o.points_per_cluster = static_cast<int>(v.Int("points_per_cluster", path));
  o.point_width = static_cast<int>(v.Int("point_width", path));
  o.hidden_width = static_cast<int>(v.Int("hidden_width", path));
  o.max_rounds = static_cast<int>(v.Int("max_rounds", path));
  o.min_instance_points = static_cast<int>(v.Int("min_instance_points", path));
  o.graph.mesh_min_vertices = static_cast<int>(v.Int("mesh_min_vertices", path));
  o.graph.samples_per_segment = static_cast<int>(v.Int("samples_per_segment", path));
  o.graph.knn.neighbors = static_cast<int>(v.Int("knn_neighbors", path));
  o.graph.knn.normal_neighbors = static_cast<int>(v.Int("knn_normal_neighbors", path));
  o.graph.knn.min_vertices = static_cast<int>(v.Int("knn_min_vertices", path));
  o.merge_threshold = v.Double("merge_threshold", path);
  o.graph.mesh_k_threshold = v.Double("mesh_k_threshold", path);
  o.graph.knn.max_edge_m = v.Double("knn_max_edge_m", path);
  o.graph.knn.k_threshold = v.Double("knn_k_threshold", path);
  o.classes = SplitClasses(v.String("classes", path));
  try {
    o.graph.source = ParseSegmentSource(v.String("segments", path));
    o.Check();
  } catch (const InputError& e) {
    throw InputError(path, "bad segmenter options: " + e.reason());
  }
  return o;
}

}  // namespace segnet

void LearnedSegmenterOptions::Check() const {
  CAOA_CHECK_INPUT(points_per_cluster >= 4 && points_per_cluster <= 4096, "points_per_cluster",
                   "must be in [4, 4096]");
  CAOA_CHECK_INPUT(point_width >= 4 && point_width <= 4096, "point_width", "must be in [4, 4096]");
  CAOA_CHECK_INPUT(hidden_width >= 4 && hidden_width <= 4096, "hidden_width",
                   "must be in [4, 4096]");
  CAOA_CHECK_INPUT(
      classes.size() >= 2 && classes.front().empty() && classes.back() == kStructureClass,
      "classes", "must be \"\" (none), the synsets, then \"structure\"");
  for (size_t k = 1; k + 1 < classes.size(); ++k) {
    CAOA_CHECK_INPUT(!classes[k].empty() && classes[k] != kStructureClass &&
                         classes[k].find(',') == std::string::npos,
                     "classes", "class " << k << " '" << classes[k] << "' is no synset");
  }
  graph.Check();
  CAOA_CHECK_INPUT(merge_threshold > 0.0 && merge_threshold < 1.0, "merge_threshold",
                   "must be in (0, 1)");
  CAOA_CHECK_INPUT(max_rounds >= 0, "max_rounds", "must be >= 0");
  CAOA_CHECK_INPUT(min_instance_points >= 1, "min_instance_points", "must be >= 1");
}

LearnedSegmenter::LearnedSegmenter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

LearnedSegmenter::LearnedSegmenter(LearnedSegmenterOptions options, uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  torch::manual_seed(seed);
  impl_->options = std::move(options);
  impl_->net = segnet::SegmenterNet(impl_->options.point_width, impl_->options.hidden_width,
                                    static_cast<int>(impl_->options.classes.size()));
  impl_->net->eval();
}

LearnedSegmenter::~LearnedSegmenter() = default;
LearnedSegmenter::LearnedSegmenter(LearnedSegmenter&&) noexcept = default;
LearnedSegmenter& LearnedSegmenter::operator=(LearnedSegmenter&&) noexcept = default;

const LearnedSegmenterOptions& LearnedSegmenter::options() const { return impl_->options; }
LearnedSegmenterOptions& LearnedSegmenter::mutable_options() { return impl_->options; }

LearnedSegmenter LearnedSegmenter::Load(const std::string& path) {
  const CheckpointHeader header = ReadCheckpointHeader(path, kLearnedSegmenterKind);
  auto impl = std::make_unique<Impl>();
  impl->options = segnet::OptionsFromValues(header.options, path);
  impl->net = segnet::SegmenterNet(impl->options.point_width, impl->options.hidden_width,
                                   static_cast<int>(impl->options.classes.size()));
  LoadCheckpoint(path, kLearnedSegmenterKind, *impl->net, nullptr);
  impl->net->eval();
  return LearnedSegmenter(std::move(impl));
}

void LearnedSegmenter::Save(const std::string& path) const {
  CheckpointHeader header;
  header.kind = kLearnedSegmenterKind;
  header.options = segnet::OptionValues(impl_->options);
  SaveCheckpoint(path, header, *impl_->net, nullptr);
}

bool IsLearnedSegmenterFile(const std::string& path) {
  if (!FileExists(path)) return false;
  try {
    return ReadCheckpointHeader(path).kind == kLearnedSegmenterKind;
  } catch (const Error&) {
    return false;
  }
}

std::vector<SegmentedInstance> LearnedSegmenter::Segment(const std::string& scene_id,
                                                         const TriangleMesh& scan,
                                                         const Segmentation* file_segments) const {
  return SegmentGraphed(BuildSegmentGraph(scene_id, scan, file_segments, impl_->options.graph));
}

std::vector<SegmentedInstance> LearnedSegmenter::SegmentGraphed(const SegmentGraph& graph,
                                                                double threshold) const {
  using segnet::Cluster;
  const LearnedSegmenterOptions& options = impl_->options;
  if (threshold < 0.0) threshold = options.merge_threshold;
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  segnet::SegmenterNetImpl& net = *impl_->net;
  const int num_segments = graph.num_segments();
  std::vector<Cluster> clusters(num_segments);
  std::vector<bool> alive(num_segments, true);
  std::vector<std::map<int, int>> neighbors(num_segments);  // Cluster -> contact edges.
  for (int s = 0; s < num_segments; ++s) {
    clusters[s].segments = {s};
    clusters[s].stats = graph.stats[s];
  }
  for (const SegmentEdge& e : graph.edges) {
    neighbors[e.a][e.b] += e.count;
    neighbors[e.b][e.a] += e.count;
  }
  auto embed = [&](int first) {
    std::vector<const Cluster*> batch;
    for (size_t c = first; c < clusters.size(); ++c) batch.push_back(&clusters[c]);
    if (batch.empty()) return torch::zeros({0, options.point_width});
    const auto [points, descriptors] =
        segnet::ClusterInputs(graph, batch, options.points_per_cluster);
    return net.Embed(points, descriptors);
  };
  torch::Tensor embeddings = embed(0);
  std::map<std::pair<int, int>, float> affinity;  // Cached for living pairs.
  for (int round = 0; round < options.max_rounds; ++round) {
    std::vector<std::pair<int, int>> pairs, fresh;
    for (size_t i = 0; i < clusters.size(); ++i) {
      if (!alive[i]) continue;
      for (const auto& [j, contact] : neighbors[i]) {
        if (j <= static_cast<int>(i) || !alive[j]) continue;
        pairs.emplace_back(static_cast<int>(i), j);
        if (!affinity.count(pairs.back())) fresh.push_back(pairs.back());
      }
    }
    if (!fresh.empty()) {
      std::vector<int64_t> ia, ib;
      torch::Tensor pair_features =
          torch::zeros({static_cast<int64_t>(fresh.size()), segnet::kPairFeatures});
      float* pf = pair_features.data_ptr<float>();
      for (size_t k = 0; k < fresh.size(); ++k) {
        const auto [i, j] = fresh[k];
        ia.push_back(i);
        ib.push_back(j);
        segnet::PairFeatures(graph, clusters[i].stats, clusters[j].stats, neighbors[i].at(j),
                             pf + k * segnet::kPairFeatures);
      }
      const torch::Tensor prob =
          torch::sigmoid(net.Affinity(embeddings.index_select(0, torch::tensor(ia)),
                                      embeddings.index_select(0, torch::tensor(ib)), pair_features))
              .contiguous();
      const float* pr = prob.data_ptr<float>();
      for (size_t k = 0; k < fresh.size(); ++k) affinity[fresh[k]] = pr[k];
    }
    std::vector<std::pair<float, std::pair<int, int>>> candidates;
    for (const auto& pair : pairs) {
      const float a = affinity.at(pair);
      if (a > threshold) candidates.push_back({a, pair});
    }
    if (candidates.empty()) break;
    std::sort(candidates.begin(), candidates.end(), [](const auto& x, const auto& y) {
      return x.first != y.first ? x.first > y.first : x.second < y.second;
    });
    const int first_new = static_cast<int>(clusters.size());
    std::vector<bool> used(clusters.size(), false);
    for (const auto& [a, pair] : candidates) {
      const auto [i, j] = pair;
      if (used[i] || used[j]) continue;
      used[i] = used[j] = true;
      alive[i] = alive[j] = false;
      Cluster merged;
      merged.segments = clusters[i].segments;
      merged.segments.insert(merged.segments.end(), clusters[j].segments.begin(),
                             clusters[j].segments.end());
      std::sort(merged.segments.begin(), merged.segments.end());
      merged.stats = clusters[i].stats;
      merged.stats.Add(clusters[j].stats);
      const int id = static_cast<int>(clusters.size());
      std::map<int, int> merged_neighbors;
      for (int side : {i, j}) {
        for (const auto& [k, contact] : neighbors[side]) {
          if (k == i || k == j) continue;
          merged_neighbors[k] += contact;
          neighbors[k].erase(side);
        }
      }
      for (const auto& [k, contact] : merged_neighbors) neighbors[k][id] = contact;
      clusters.push_back(std::move(merged));
      neighbors.push_back(std::move(merged_neighbors));
      alive.push_back(true);
      used.push_back(true);
    }
    embeddings = torch::cat({embeddings, embed(first_new)}, 0);
  }

  std::vector<int> final_clusters;
  for (size_t c = 0; c < clusters.size(); ++c) {
    if (alive[c]) final_clusters.push_back(static_cast<int>(c));
  }
  std::vector<SegmentedInstance> instances;
  if (final_clusters.empty()) return instances;
  std::vector<int64_t> index(final_clusters.begin(), final_clusters.end());
  const torch::Tensor probs =
      torch::softmax(net.Classify(embeddings.index_select(0, torch::tensor(index))), 1)
          .contiguous();
  const int num_classes = static_cast<int>(options.classes.size());
  const float* pr = probs.data_ptr<float>();
  for (size_t k = 0; k < final_clusters.size(); ++k) {
    const Cluster& cluster = clusters[final_clusters[k]];
    if (cluster.stats.count < options.min_instance_points) continue;
    const float* row = pr + k * num_classes;
    const int best = static_cast<int>(std::max_element(row, row + num_classes) - row);
    if (best == num_classes - 1) continue;  // Structure.
    SegmentedInstance instance;
    for (int s : cluster.segments) {
      instance.vertices.insert(instance.vertices.end(), graph.segment_vertices[s].begin(),
                               graph.segment_vertices[s].end());
    }
    std::sort(instance.vertices.begin(), instance.vertices.end());
    instance.synset = options.classes[best];
    instance.confidence = row[best];
    for (int c = 1; c + 1 < num_classes; ++c) {
      instance.ranked_synsets.emplace_back(options.classes[c], row[c]);
    }
    std::stable_sort(instance.ranked_synsets.begin(), instance.ranked_synsets.end(),
                     [](const auto& x, const auto& y) { return x.second > y.second; });
    instances.push_back(std::move(instance));
  }
  std::sort(instances.begin(), instances.end(),
            [](const SegmentedInstance& a, const SegmentedInstance& b) {
              return a.vertices.front() < b.vertices.front();
            });
  return instances;
}

}  // namespace caoa
