#include "caoa/segnet/learned_train.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <map>
#include <mutex>
#include <set>

#include "caoa/nn/train_loop.h"
#include "caoa/segnet/learned_internal.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/manifest.h"
#include "caoa/util/parallel.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/sha256.h"
#include "caoa/util/timer.h"

namespace caoa {
namespace {

using segnet::Cluster;

// A training scene: its graph, each segment's truth group (a ScanNet instance of the scene, -1
// unannotated) and each group's class (index into the classes).
struct TrainScene {
  std::string scene_id;
  SegmentGraph graph;
  std::vector<int> segment_group;
  std::map<int, int> group_class;
  std::vector<std::vector<int>> group_segments;  // Group -> its segments (groups >= 0 only).
  std::vector<std::vector<std::pair<int, int>>> adjacency;  // Segment -> (segment, contact).
  SceneTruth truth;                                         // Held-out scenes only.
};

std::vector<ScanAnnotation> WorldAnnotations(const std::string& world_dir, int first, int max) {
  const std::string dir = JoinPaths(world_dir, "s2c_completion/per_scene");
  CAOA_CHECK_INPUT(DirectoryExists(dir), dir, "S2C-Completion per-scene folder not found");
  std::vector<ScanAnnotation> scans = ReadS2cFolder(dir);
  CAOA_CHECK_INPUT(!scans.empty(), dir, "no per-scene annotation files");
  CAOA_CHECK_INPUT(first < static_cast<int>(scans.size()), dir,
                   "first scene " << first << " but only " << scans.size() << " scans");
  scans.erase(scans.begin(), scans.begin() + first);
  if (max > 0 && static_cast<int>(scans.size()) > max) scans.resize(max);
  return scans;
}

const Segmentation* SegmentsOf(const ScanNetScene& scene) {
  return scene.segmentation.seg_indices.empty() ? nullptr : &scene.segmentation;
}

// The class of every instance of the scene: structure (wall, floor, ceiling), the synset of
// the CAD model annotated on it (MakeSceneTruth, also resolved ones), or none.
std::map<int, int> InstanceClasses(const ScanNetScene& scene, const SceneTruth& truth,
                                   const std::map<std::string, int>& class_index,
                                   int structure_class) {
  std::map<int, int> classes;
  const ScanInstances& instances = scene.instances;
  for (size_t i = 0; i < instances.instances.size(); ++i) {
    const ScanInstance& instance = instances.instances[i];
    const bool structure = instance.nostuff_index < 0 || instance.label == "ceiling";
    classes[static_cast<int>(i)] = structure ? structure_class : 0;
  }
  for (const TruthInstance& t : truth.instances) {
    if (t.vertices.empty() || t.synset.empty()) continue;
    const int instance = instances.vertex_instance[t.vertices.front()];
    const auto it = class_index.find(t.synset);
    if (instance >= 0 && it != class_index.end() && classes[instance] == 0) {
      classes[instance] = it->second;
    }
  }
  return classes;
}

TrainScene MakeTrainScene(const std::string& world_dir, const ScanAnnotation& annotation,
                          const SegmentGraphOptions& graph_options, bool keep_truth,
                          const std::map<std::string, int>& class_index, int structure_class) {
  const ScanNetScene scene =
      ReadScanNetScene(JoinPaths(world_dir, "scans/" + annotation.id_scan), annotation.id_scan);
  TrainScene out;
  out.scene_id = annotation.id_scan;
  out.graph = BuildSegmentGraph(annotation.id_scan, scene.mesh, SegmentsOf(scene), graph_options);
  const SceneTruth truth = MakeSceneTruth(scene, annotation);
  out.group_class = InstanceClasses(scene, truth, class_index, structure_class);
  const std::vector<int>& vertex_instance = scene.instances.vertex_instance;
  const int num_segments = out.graph.num_segments();
  out.segment_group.assign(num_segments, -1);
  int max_group = -1;
  for (int s = 0; s < num_segments; ++s) {
    std::map<int, int> count;
    for (int v : out.graph.segment_vertices[s]) {
      ++count[vertex_instance.empty() ? -1 : vertex_instance[v]];
    }
    const int g = std::max_element(count.begin(), count.end(), [](const auto& a, const auto& b) {
                    return a.second < b.second;
                  })->first;
    out.segment_group[s] = g;
    max_group = std::max(max_group, g);
  }
  out.group_segments.resize(max_group + 1);
  for (int s = 0; s < num_segments; ++s) {
    if (out.segment_group[s] >= 0) out.group_segments[out.segment_group[s]].push_back(s);
  }
  out.adjacency.resize(num_segments);
  for (const SegmentEdge& e : out.graph.edges) {
    out.adjacency[e.a].emplace_back(e.b, e.count);
    out.adjacency[e.b].emplace_back(e.a, e.count);
  }
  if (keep_truth) {
    out.truth = truth;
  } else {
    // Training needs the segments' sizes (in stats) only.
    for (auto& vertices : out.graph.segment_vertices) std::vector<int>().swap(vertices);
  }
  return out;
}

// A training state: clusters as the agglomeration meets them (each group cut into connected
// parts grown from random seeds over the segment graph: from one part per segment to the whole
// instance), the adjacent pairs among them (label: same instance) and each cluster's class.
struct TrainState {
  std::vector<Cluster> clusters;
  std::vector<int> cluster_class;         // -1: unannotated (no class loss).
  std::vector<std::array<int, 3>> pairs;  // (cluster, cluster, contact).
  std::vector<float> pair_label;
};

TrainState SampleState(const TrainScene& scene, int max_pairs, Rng* rng) {
  const int num_segments = scene.graph.num_segments();
  std::vector<int> part(num_segments, -1);
  int num_parts = 0;
  for (size_t g = 0; g < scene.group_segments.size(); ++g) {
    const std::vector<int>& segments = scene.group_segments[g];
    if (segments.empty()) continue;
    const int n = static_cast<int>(segments.size());
    int k = 1;
    if (n > 1 && !rng->Bernoulli(0.15)) {
      const double u = rng->Uniform();
      k = 1 + static_cast<int>(std::floor(u * u * n));
      k = std::min(k, n);
    }
    // k seeds, then random frontier growth within the group; unreached segments seed new parts.
    std::vector<int> order = segments;
    for (int i = n - 1; i > 0; --i) std::swap(order[i], order[rng->UniformInt(0, i)]);
    std::vector<int> frontier;
    auto seed = [&](int s) {
      part[s] = num_parts++;
      frontier.push_back(s);
    };
    for (int i = 0; i < k; ++i) seed(order[i]);
    size_t next_seed = k;
    while (true) {
      while (!frontier.empty()) {
        const int pick = rng->UniformInt(0, static_cast<int>(frontier.size()) - 1);
        const int s = frontier[pick];
        frontier[pick] = frontier.back();
        frontier.pop_back();
        for (const auto& [t, contact] : scene.adjacency[s]) {
          if (part[t] < 0 && scene.segment_group[t] == static_cast<int>(g)) {
            part[t] = part[s];
            frontier.push_back(t);
          }
        }
      }
      while (next_seed < order.size() && part[order[next_seed]] >= 0) ++next_seed;
      if (next_seed >= order.size()) break;
      seed(order[next_seed]);
    }
  }
  std::vector<int> part_group;
  for (int s = 0; s < num_segments; ++s) {
    if (part[s] < 0) part[s] = num_parts++;  // Unannotated: alone.
  }
  TrainState state;
  state.clusters.resize(num_parts);
  part_group.assign(num_parts, -1);
  for (int s = 0; s < num_segments; ++s) {
    Cluster& c = state.clusters[part[s]];
    c.segments.push_back(s);
    c.stats.Add(scene.graph.stats[s]);
    part_group[part[s]] = scene.segment_group[s];
  }
  std::map<std::pair<int, int>, int> contact;
  for (const SegmentEdge& e : scene.graph.edges) {
    const int a = part[e.a], b = part[e.b];
    if (a == b || part_group[a] < 0 || part_group[b] < 0) continue;
    contact[{std::min(a, b), std::max(a, b)}] += e.count;
  }
  std::vector<std::array<int, 3>> positives, negatives;
  for (const auto& [key, count] : contact) {
    (part_group[key.first] == part_group[key.second] ? positives : negatives)
        .push_back({key.first, key.second, count});
  }
  auto shuffle = [&](std::vector<std::array<int, 3>>* v) {
    for (int i = static_cast<int>(v->size()) - 1; i > 0; --i) {
      std::swap((*v)[i], (*v)[rng->UniformInt(0, i)]);
    }
  };
  shuffle(&positives);
  shuffle(&negatives);
  const size_t take_pos = std::min(positives.size(), static_cast<size_t>(max_pairs / 2));
  const size_t take_neg = std::min(negatives.size(), static_cast<size_t>(max_pairs) - take_pos);
  // Only the clusters the pairs use (and, for the classes, whole small groups) are embedded.
  std::map<int, int> remap;
  TrainState out;
  auto use = [&](int c) {
    const auto [it, inserted] = remap.emplace(c, static_cast<int>(out.clusters.size()));
    if (inserted) {
      out.clusters.push_back(state.clusters[c]);
      const int g = part_group[c];
      out.cluster_class.push_back(g < 0 ? -1 : scene.group_class.at(g));
    }
    return it->second;
  };
  for (size_t k = 0; k < take_pos + take_neg; ++k) {
    const auto& p = k < take_pos ? positives[k] : negatives[k - take_pos];
    const int a = use(p[0]), b = use(p[1]);
    out.pairs.push_back({a, b, p[2]});
    out.pair_label.push_back(k < take_pos ? 1.0f : 0.0f);
  }
  // The class head sees whole instances too (what the merging ends with): up to a quarter of
  // max_pairs groups, in random order (no pairs).
  std::vector<int> groups;
  for (size_t g = 0; g < scene.group_segments.size(); ++g) {
    if (!scene.group_segments[g].empty()) groups.push_back(static_cast<int>(g));
  }
  for (int i = static_cast<int>(groups.size()) - 1; i > 0; --i) {
    std::swap(groups[i], groups[rng->UniformInt(0, i)]);
  }
  groups.resize(std::min<size_t>(groups.size(), std::max(1, max_pairs / 4)));
  for (int g : groups) {
    Cluster whole;
    whole.segments = scene.group_segments[g];
    for (int s : whole.segments) whole.stats.Add(scene.graph.stats[s]);
    out.clusters.push_back(std::move(whole));
    out.cluster_class.push_back(scene.group_class.at(g));
  }
  return out;
}

struct StateLoss {
  torch::Tensor loss;
  double pair_loss = 0.0, class_loss = 0.0;
};

StateLoss LossOfStates(segnet::SegmenterNetImpl& net, const std::vector<const TrainScene*>& scenes,
                       const std::vector<TrainState>& states, int points_per_cluster,
                       double class_weight, const torch::Tensor& class_weights) {
  std::vector<torch::Tensor> logits, labels, weights, class_logits, class_targets;
  for (size_t k = 0; k < states.size(); ++k) {
    const TrainState& state = states[k];
    if (state.clusters.empty()) continue;
    std::vector<const Cluster*> batch;
    for (const Cluster& c : state.clusters) batch.push_back(&c);
    const auto [points, descriptors] =
        segnet::ClusterInputs(scenes[k]->graph, batch, points_per_cluster);
    const torch::Tensor e = net.Embed(points, descriptors);
    if (!state.pairs.empty()) {
      std::vector<int64_t> ia, ib;
      torch::Tensor pair =
          torch::zeros({static_cast<int64_t>(state.pairs.size()), segnet::kPairFeatures});
      float* pf = pair.data_ptr<float>();
      for (size_t p = 0; p < state.pairs.size(); ++p) {
        const auto& [a, b, contact] = state.pairs[p];
        ia.push_back(a);
        ib.push_back(b);
        segnet::PairFeatures(scenes[k]->graph, state.clusters[a].stats, state.clusters[b].stats,
                             contact, pf + p * segnet::kPairFeatures);
      }
      logits.push_back(net.Affinity(e.index_select(0, torch::tensor(ia)),
                                    e.index_select(0, torch::tensor(ib)), pair));
      const torch::Tensor y = torch::tensor(state.pair_label);
      labels.push_back(y);
      // Positives and negatives weigh the same in each state.
      const double pos = y.sum().item<double>(), neg = y.numel() - pos;
      weights.push_back(torch::where(y > 0.5, torch::full_like(y, pos > 0 ? 0.5 / pos : 0.0),
                                     torch::full_like(y, neg > 0 ? 0.5 / neg : 0.0)));
    }
    std::vector<int64_t> keep, target;
    for (size_t c = 0; c < state.cluster_class.size(); ++c) {
      if (state.cluster_class[c] >= 0) {
        keep.push_back(static_cast<int64_t>(c));
        target.push_back(state.cluster_class[c]);
      }
    }
    if (!keep.empty()) {
      class_logits.push_back(net.Classify(e.index_select(0, torch::tensor(keep))));
      class_targets.push_back(torch::tensor(target));
    }
  }
  StateLoss out;
  out.loss = torch::zeros({});
  const double n = std::max<size_t>(states.size(), 1);
  if (!logits.empty()) {
    const torch::Tensor pair_loss =
        (torch::binary_cross_entropy_with_logits(torch::cat(logits), torch::cat(labels), {}, {},
                                                 at::Reduction::None) *
         torch::cat(weights))
            .sum() /
        n;
    out.pair_loss = pair_loss.item<double>();
    out.loss = out.loss + pair_loss;
  }
  if (!class_logits.empty()) {
    const torch::Tensor class_loss = torch::nn::functional::cross_entropy(
        torch::cat(class_logits), torch::cat(class_targets),
        torch::nn::functional::CrossEntropyFuncOptions().weight(class_weights));
    out.class_loss = class_loss.item<double>();
    out.loss = out.loss + class_weight * class_loss;
  }
  return out;
}

}  // namespace

void LearnedSegmenterTrainOptions::Check() const {
  CAOA_CHECK_INPUT(!world_dir.empty(), "--train-world", "the training world is required");
  CAOA_CHECK_INPUT(max_scenes >= 0, "max_scenes", "must be >= 0");
  CAOA_CHECK_INPUT(holdout_scenes >= 1, "holdout_scenes", "must be >= 1");
  CAOA_CHECK_INPUT(knn_share >= 0.0 && knn_share <= 1.0, "knn_share", "must be in [0, 1]");
  CAOA_CHECK_INPUT(max_pairs_per_scene >= 2, "max_pairs_per_scene", "must be >= 2");
  CAOA_CHECK_INPUT(class_loss_weight >= 0.0, "class_loss_weight", "must be >= 0");
  CAOA_CHECK_INPUT(!thresholds.empty(), "thresholds", "at least one merge threshold");
  for (double t : thresholds) {
    CAOA_CHECK_INPUT(t > 0.0 && t < 1.0, "thresholds", "must be in (0, 1)");
  }
  CAOA_CHECK_INPUT(num_threads >= 1, "num_threads", "must be >= 1");
  loop.Check();
}

LearnedSegmenterTrainResult TrainLearnedSegmenter(const LearnedSegmenterTrainOptions& options,
                                                  LearnedSegmenter* segmenter_out) {
  options.Check();
  LearnedSegmenterTrainResult result;
  const std::vector<ScanAnnotation> scans =
      WorldAnnotations(options.world_dir, 0, options.max_scenes);
  CAOA_CHECK_INPUT(static_cast<int>(scans.size()) > options.holdout_scenes, options.world_dir,
                   scans.size() << " annotated scenes, not more than the " << options.holdout_scenes
                                << " held out");
  std::set<std::string> synsets;
  for (const ScanAnnotation& scan : scans) {
    for (const AlignedModel& model : scan.aligned_models) synsets.insert(model.catid_cad);
  }
  LearnedSegmenterOptions model_options = options.segmenter;
  model_options.classes = {""};
  model_options.classes.insert(model_options.classes.end(), synsets.begin(), synsets.end());
  model_options.classes.push_back(kStructureClass);
  std::map<std::string, int> class_index;
  for (size_t c = 0; c < model_options.classes.size(); ++c) {
    class_index[model_options.classes[c]] = static_cast<int>(c);
  }
  const int structure_class = static_cast<int>(model_options.classes.size()) - 1;
  model_options.Check();

  const int num_scenes = static_cast<int>(scans.size());
  const int num_train = num_scenes - options.holdout_scenes;
  result.train_scenes = num_train;
  result.holdout_scenes = options.holdout_scenes;
  std::vector<TrainScene> scenes(num_scenes);
  {
    const Timer timer;
    Progress progress("segmenter scenes", num_scenes);
    std::mutex mutex;
    ParallelFor(num_scenes, options.num_threads, [&](int k) {
      SegmentGraphOptions graph = model_options.graph;
      const bool holdout = k >= num_train;
      // Held-out scenes are segmented as at inference (auto: their segs files); a seeded share
      // of the training scenes by the k-NN rule.
      Rng rng(DeriveSeed(options.loop.seed, "segmenter_knn", k));
      if (!holdout && rng.Bernoulli(options.knn_share)) graph.source = SegmentSource::kKnn;
      scenes[k] =
          MakeTrainScene(options.world_dir, scans[k], graph, holdout, class_index, structure_class);
      std::lock_guard<std::mutex> lock(mutex);
      progress.Advance();
    });
    progress.Finish();
    result.read_seconds = timer.ElapsedSeconds();
  }

  // Class weights against the imbalance (chairs and "none" dominate): 1 / sqrt(instances of the
  // class in the training scenes), normalised to mean 1 over the classes that occur.
  std::vector<double> class_count(model_options.classes.size(), 0.0);
  for (int k = 0; k < num_train; ++k) {
    for (size_t g = 0; g < scenes[k].group_segments.size(); ++g) {
      if (!scenes[k].group_segments[g].empty()) {
        class_count[scenes[k].group_class.at(static_cast<int>(g))] += 1.0;
      }
    }
  }
  std::vector<float> weights(class_count.size(), 0.0f);
  double weight_sum = 0.0;
  int occurring = 0;
  for (size_t c = 0; c < class_count.size(); ++c) {
    if (class_count[c] > 0) {
      weights[c] = static_cast<float>(1.0 / std::sqrt(class_count[c]));
      weight_sum += weights[c];
      ++occurring;
    }
  }
  for (float& w : weights)
    w = occurring > 0 ? static_cast<float>(w * occurring / weight_sum) : 1.0f;
  const torch::Tensor class_weights = options.balance_classes
                                          ? torch::tensor(weights)
                                          : torch::ones({static_cast<int64_t>(weights.size())});

  LearnedSegmenter segmenter(model_options, options.loop.seed);
  segnet::SegmenterNetImpl& net = *segmenter.impl().net;
  torch::optim::AdamW optimizer(net.parameters(),
                                torch::optim::AdamWOptions(options.loop.learning_rate)
                                    .weight_decay(options.loop.weight_decay));
  const size_t batch_size = options.loop.batch_size;
  const int points = model_options.points_per_cluster;
  TrainingHooks hooks;
  hooks.steps_per_epoch = (num_train + batch_size - 1) / batch_size;
  hooks.train_epoch = [&](int epoch, DataParallel& parallel, Progress* progress) {
    net.train();
    std::vector<int> order(num_train);
    for (int i = 0; i < num_train; ++i) order[i] = i;
    Rng rng(DeriveSeed(options.loop.seed, "segmenter_order", epoch));
    for (int i = num_train - 1; i > 0; --i) std::swap(order[i], order[rng.UniformInt(0, i)]);
    double loss_sum = 0.0;
    for (const BatchShard& shard : parallel.Batches(order.size(), batch_size)) {
      std::vector<const TrainScene*> batch;
      std::vector<TrainState> states;
      for (size_t i = shard.local_begin; i < shard.local_end; ++i) {
        batch.push_back(&scenes[order[i]]);
        Rng state_rng(DeriveSeed(options.loop.seed, "segmenter_state",
                                 static_cast<uint64_t>(epoch) * 1000003ull + order[i]));
        states.push_back(SampleState(scenes[order[i]], options.max_pairs_per_scene, &state_rng));
      }
      optimizer.zero_grad();
      if (!batch.empty()) {
        const StateLoss loss =
            LossOfStates(net, batch, states, points, options.class_loss_weight, class_weights);
        loss.loss.backward();
        loss_sum += loss.loss.item<double>() * batch.size();
        progress->Advance(1, StrCat("pair ", loss.pair_loss, " class ", loss.class_loss));
      } else {
        progress->Advance(1);
      }
      parallel.AverageGradients(net, batch.size(), shard.global_size());
      optimizer.step();
    }
    return parallel.Sum({loss_sum})[0] / num_train;
  };
  auto score_holdout = [&](double threshold) {
    std::vector<SceneTruth> truths;
    std::vector<std::vector<SegmentedInstance>> instances;
    for (int k = num_train; k < num_scenes; ++k) {
      truths.push_back(scenes[k].truth);
      instances.push_back(segmenter.SegmentGraphed(scenes[k].graph, threshold));
    }
    return ScoreSegmentation(truths, instances, 0.5);
  };
  hooks.validate = [&](EpochRecord* record) {
    net.eval();
    torch::NoGradGuard no_grad;
    double loss = 0.0, pair = 0.0, cls = 0.0;
    for (int k = num_train; k < num_scenes; ++k) {
      Rng rng(DeriveSeed(options.loop.seed, "segmenter_validation", k));
      const std::vector<TrainState> states = {
          SampleState(scenes[k], options.max_pairs_per_scene, &rng)};
      const StateLoss l =
          LossOfStates(net, {&scenes[k]}, states, points, options.class_loss_weight, class_weights);
      loss += l.loss.item<double>();
      pair += l.pair_loss;
      cls += l.class_loss;
    }
    const double n = options.holdout_scenes;
    record->validation_loss = loss / n;
    const SegmentationMetrics m = score_holdout(model_options.merge_threshold);
    record->metrics = {{"pair_loss", pair / n},
                       {"class_loss", cls / n},
                       {"ap50_agnostic", m.ap_agnostic},
                       {"ap50_class", m.ap_class},
                       {"recall50", m.recall_at_threshold}};
  };
  const TrainingRun run =
      NamedTrainingRun(options.loop.output_dir, "segmenter", kLearnedSegmenterKind,
                       segnet::OptionValues(model_options));
  const Timer train_timer;
  result.history = RunTrainingLoop(options.loop, run, net, optimizer, hooks).history;
  result.train_seconds = train_timer.ElapsedSeconds();
  net.eval();

  // The merge threshold: the best class-aware AP@0.5 on the held-out scenes (then agnostic AP).
  double best_ap = -1.0, best_agnostic = -1.0;
  for (double t : options.thresholds) {
    const SegmentationMetrics m = score_holdout(t);
    result.threshold_metrics.emplace_back(t, m);
    LOG(INFO) << "segmenter: held-out AP@0.5 at merge threshold " << t << ": class-aware "
              << m.ap_class << ", agnostic " << m.ap_agnostic << ", recall "
              << m.recall_at_threshold;
    if (m.ap_class > best_ap || (m.ap_class == best_ap && m.ap_agnostic > best_agnostic)) {
      best_ap = m.ap_class;
      best_agnostic = m.ap_agnostic;
      result.chosen_threshold = t;
    }
  }
  segmenter.mutable_options().merge_threshold = result.chosen_threshold;
  if (!options.loop.output_dir.empty()) {
    result.model_path = JoinPaths(options.loop.output_dir, "learned.pt");
    segmenter.Save(result.model_path);
    nlohmann::json manifest = ManifestProvenance(options.command);
    manifest["model"] = {{"file", "learned.pt"},
                         {"kind", kLearnedSegmenterKind},
                         {"sha256", Sha256OfFile(result.model_path)},
                         {"bytes", FileSize(result.model_path)}};
    manifest["data"] = {{"world", options.world_dir},
                        {"train_scenes", num_train},
                        {"holdout_scenes", options.holdout_scenes},
                        {"knn_share", options.knn_share},
                        {"balance_classes", options.balance_classes}};
    manifest["seed"] = options.loop.seed;
    manifest["options"] = segnet::OptionValues(segmenter.options()).ToString();
    manifest["loop"] = {{"epochs", options.loop.epochs},
                        {"batch_size", options.loop.batch_size},
                        {"learning_rate", options.loop.learning_rate},
                        {"weight_decay", options.loop.weight_decay},
                        {"threads", options.loop.num_threads}};
    nlohmann::json epochs = nlohmann::json::array();
    for (const EpochRecord& r : result.history) {
      nlohmann::json row = {{"epoch", r.epoch},
                            {"train_loss", r.train_loss},
                            {"validation_loss", r.validation_loss},
                            {"seconds", r.seconds}};
      for (const auto& [name, value] : r.metrics) row[name] = value;
      epochs.push_back(row);
    }
    manifest["epochs"] = epochs;
    nlohmann::json thresholds = nlohmann::json::array();
    for (const auto& [t, m] : result.threshold_metrics) {
      thresholds.push_back({{"merge_threshold", t},
                            {"ap50_class", m.ap_class},
                            {"ap50_agnostic", m.ap_agnostic},
                            {"recall50", m.recall_at_threshold}});
    }
    manifest["holdout_thresholds"] = thresholds;
    manifest["chosen_merge_threshold"] = result.chosen_threshold;
    manifest["read_seconds"] = result.read_seconds;
    manifest["train_seconds"] = result.train_seconds;
    WriteManifest(JoinPaths(options.loop.output_dir, "manifest.json"), manifest);
  }
  if (segmenter_out != nullptr) *segmenter_out = std::move(segmenter);
  return result;
}

SegmentFunction LoadSegmentFunction(const std::string& path, double merge_threshold) {
  if (IsLearnedSegmenterFile(path)) {
    auto segmenter = std::make_shared<LearnedSegmenter>(LearnedSegmenter::Load(path));
    if (merge_threshold > 0.0) {
      CAOA_CHECK_INPUT(merge_threshold < 1.0, "--merge-threshold", "must be in (0, 1)");
      segmenter->mutable_options().merge_threshold = merge_threshold;
    }
    return [segmenter](const std::string& scene_id, const TriangleMesh& scan,
                       const Segmentation* segments) {
      return segmenter->Segment(scene_id, scan, segments);
    };
  }
  CAOA_CHECK_INPUT(merge_threshold <= 0.0, path,
                   "--merge-threshold applies to the learned segmenter only");
  auto segmenter = std::make_shared<InstanceSegmenter>(InstanceSegmenter::Load(path));
  return [segmenter](const std::string& scene_id, const TriangleMesh& scan,
                     const Segmentation* segments) {
    CAOA_CHECK_INPUT(!scan.vertices.empty(), scene_id, "the scan has no vertices");
    for (const Vector3f& p : scan.vertices) {
      CAOA_CHECK_INPUT(p.allFinite(), scene_id, "the scan has non-finite vertex coordinates");
    }
    return segmenter->Segment(scan.vertices, segments);
  };
}

SegmentationMetrics EvaluateSegmentFunction(const SegmentFunction& segment,
                                            const SegmenterEvalOptions& options) {
  options.Check();
  const std::vector<ScanAnnotation> scans =
      WorldAnnotations(options.world_dir, options.first_scene, options.max_scenes);
  const int n = static_cast<int>(scans.size());
  std::vector<SceneTruth> truths(n);
  std::vector<std::vector<SegmentedInstance>> instances(n);
  std::vector<double> seconds(n), cpu_seconds(n);
  Progress progress("segmenter evaluation", n);
  std::mutex mutex;
  ParallelFor(n, options.num_threads, [&](int k) {
    const ScanNetScene scene = ReadScanNetScene(
        JoinPaths(options.world_dir, "scans/" + scans[k].id_scan), scans[k].id_scan);
    truths[k] = MakeSceneTruth(scene, scans[k]);
    const Timer timer;
    const std::clock_t cpu = std::clock();
    instances[k] = segment(scene.scene_id, scene.mesh,
                           options.use_over_segmentation ? SegmentsOf(scene) : nullptr);
    cpu_seconds[k] = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
    seconds[k] = timer.ElapsedSeconds();
    std::lock_guard<std::mutex> lock(mutex);
    progress.Advance();
  });
  progress.Finish();
  SegmentationMetrics metrics = ScoreSegmentation(truths, instances, options.iou_threshold);
  if (n > 0) {
    double sum = 0.0;
    for (double s : seconds) sum += s;
    metrics.mean_seconds_per_scene = sum / n;
    // Process CPU time is per scene only when scenes run one at a time.
    if (options.num_threads == 1) {
      double cpu = 0.0;
      for (double c : cpu_seconds) cpu += c;
      metrics.mean_cpu_seconds_per_scene = cpu / n;
    }
    std::sort(seconds.begin(), seconds.end());
    metrics.median_seconds_per_scene = seconds[n / 2];
  }
  return metrics;
}

SceneTruth MakePointCloudTruth(const ScanNetPointCloud& cloud, const ScanAnnotation& annotation) {
  SceneTruth truth;
  truth.scene_id = cloud.scene_id;
  truth.num_vertices = static_cast<int>(cloud.positions.size());
  std::map<int, std::string> synset_of_id;
  for (const AlignedModel& model : annotation.aligned_models) {
    if (model.scannet_instance_id >= 0) synset_of_id[model.scannet_instance_id] = model.catid_cad;
  }
  std::map<int, int> truth_of_id;
  int nostuff = 0;
  for (const auto& [id, nyu40] : cloud.InstanceClasses()) {
    if (id == 0 || nyu40 == 1 || nyu40 == 2) continue;
    truth_of_id[id] = static_cast<int>(truth.instances.size());
    TruthInstance t;
    const auto it = synset_of_id.find(nostuff);
    if (it != synset_of_id.end()) t.synset = it->second;
    t.label = StrCat("nyu40:", nyu40);
    truth.instances.push_back(std::move(t));
    ++nostuff;
  }
  truth.unannotated.assign(truth.num_vertices, false);
  for (int v = 0; v < truth.num_vertices; ++v) {
    const int id = cloud.instance[v];
    if (id == 0) {
      truth.unannotated[v] = true;
      continue;
    }
    const auto it = truth_of_id.find(id);
    if (it != truth_of_id.end()) truth.instances[it->second].vertices.push_back(v);
  }
  return truth;
}

SegmentationMetrics EvaluateSegmentFunctionOnScan(const SegmentFunction& segment,
                                                  const std::string& scan_dir,
                                                  const std::string& annotation_path,
                                                  double iou_threshold,
                                                  bool use_over_segmentation) {
  CAOA_CHECK_INPUT(DirectoryExists(scan_dir), scan_dir, "scan folder not found");
  const ScanAnnotation annotation = ReadS2cScene(annotation_path);
  std::string trimmed = scan_dir;
  while (trimmed.size() > 1 && trimmed.back() == '/') trimmed.pop_back();
  const std::string scene_id = Basename(trimmed);
  const bool points = FileExists(JoinPaths(scan_dir, scene_id + "_vert_all.npy"));
  SceneTruth truth;
  std::vector<SegmentedInstance> instances;
  double seconds = 0.0, cpu = 0.0;
  if (points) {
    const ScanNetPointCloud cloud = ReadScanNetPoints(scan_dir, scene_id);
    truth = MakePointCloudTruth(cloud, annotation);
    TriangleMesh scan;
    scan.vertices = cloud.positions;
    scan.vertex_colors = cloud.colors;
    const Timer timer;
    const std::clock_t cpu0 = std::clock();
    instances = segment(scene_id, scan, nullptr);
    cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    seconds = timer.ElapsedSeconds();
  } else {
    const ScanNetScene scene = ReadScanNetScene(scan_dir, scene_id);
    truth = MakeSceneTruth(scene, annotation);
    const Timer timer;
    const std::clock_t cpu0 = std::clock();
    instances = segment(scene_id, scene.mesh, use_over_segmentation ? SegmentsOf(scene) : nullptr);
    cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    seconds = timer.ElapsedSeconds();
  }
  SegmentationMetrics metrics = ScoreSegmentation({truth}, {instances}, iou_threshold);
  metrics.mean_seconds_per_scene = metrics.median_seconds_per_scene = seconds;
  metrics.mean_cpu_seconds_per_scene = cpu;
  return metrics;
}

}  // namespace caoa
