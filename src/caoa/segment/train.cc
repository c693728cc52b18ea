// Training and evaluation of the instance segmenter on worlds of ScanNet-layout scans.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <set>
#include <sstream>

#include "caoa/io/categories.h"
#include "caoa/io/json.h"
#include "caoa/segment/features.h"
#include "caoa/segment/segment.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/parallel.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/timer.h"

namespace caoa {
namespace {

// The annotated scans of a world, in file-name order, from `first_scene` on, at most max_scenes
// (0: all).
std::vector<ScanAnnotation> WorldAnnotations(const std::string& world_dir, int first_scene,
                                             int max_scenes) {
  const std::string dir = JoinPaths(world_dir, "s2c_completion/per_scene");
  CAOA_CHECK_INPUT(DirectoryExists(dir), dir, "S2C-Completion per-scene folder not found");
  std::vector<ScanAnnotation> scans = ReadS2cFolder(dir);
  CAOA_CHECK_INPUT(!scans.empty(), dir, "no per-scene annotation files");
  CAOA_CHECK_INPUT(first_scene < static_cast<int>(scans.size()), dir,
                   "first scene " << first_scene << " but only " << scans.size() << " scans");
  scans.erase(scans.begin(), scans.begin() + first_scene);
  if (max_scenes > 0 && static_cast<int>(scans.size()) > max_scenes) scans.resize(max_scenes);
  return scans;
}

ScanNetScene ReadWorldScene(const std::string& world_dir, const std::string& scene_id) {
  return ReadScanNetScene(JoinPaths(world_dir, "scans/" + scene_id), scene_id);
}

const Segmentation* SegmentationOf(const ScanNetScene& scene) {
  return scene.segmentation.seg_indices.empty() ? nullptr : &scene.segmentation;
}

// Per vertex: the truth instance (index into truth.instances) or -1.
std::vector<int> TruthOfVertex(const SceneTruth& truth) {
  std::vector<int> out(truth.num_vertices, -1);
  for (size_t t = 0; t < truth.instances.size(); ++t) {
    for (int v : truth.instances[t].vertices) out[v] = static_cast<int>(t);
  }
  return out;
}

struct Overlap {
  int best = -1;  // Truth instance of highest IoU, or -1.
  double best_iou = 0.0;
  double unannotated_share = 0.0;
  std::vector<std::pair<int, double>> ious;  // (truth, IoU) of every overlapping truth instance.
  std::map<int, int> shared;                 // Truth instance -> vertices shared with it.
};

Overlap ComputeOverlap(const std::vector<int>& vertices, const SceneTruth& truth,
                       const std::vector<int>& truth_of) {
  std::map<int, int> intersection;
  int unannotated = 0;
  for (int v : vertices) {
    CAOA_CHECK(v >= 0 && v < truth.num_vertices) << "vertex " << v << " out of range";
    if (truth_of[v] >= 0) ++intersection[truth_of[v]];
    if (truth.unannotated[v]) ++unannotated;
  }
  Overlap out;
  out.shared = intersection;
  out.unannotated_share =
      vertices.empty() ? 0.0 : static_cast<double>(unannotated) / vertices.size();
  for (const auto& [t, count] : intersection) {
    const double iou =
        static_cast<double>(count) / (vertices.size() + truth.instances[t].vertices.size() - count);
    out.ious.emplace_back(t, iou);
    if (iou > out.best_iou) {
      out.best_iou = iou;
      out.best = t;
    }
  }
  return out;
}

// All-point interpolated average precision of predictions sorted by confidence (true / false
// positives in that order) against `num_truth` instances.
double AveragePrecision(const std::vector<bool>& true_positive, int num_truth) {
  if (num_truth <= 0 || true_positive.empty()) return 0.0;
  std::vector<double> precision, recall;
  int tp = 0;
  for (size_t k = 0; k < true_positive.size(); ++k) {
    tp += true_positive[k] ? 1 : 0;
    precision.push_back(static_cast<double>(tp) / (k + 1));
    recall.push_back(static_cast<double>(tp) / num_truth);
  }
  for (int k = static_cast<int>(precision.size()) - 2; k >= 0; --k) {
    precision[k] = std::max(precision[k], precision[k + 1]);
  }
  double ap = 0.0, previous_recall = 0.0;
  for (size_t k = 0; k < precision.size(); ++k) {
    ap += (recall[k] - previous_recall) * precision[k];
    previous_recall = recall[k];
  }
  return ap;
}

struct RankedPrediction {
  double confidence;
  int scene;
  int index;  // Into instances[scene].
};

// Greedy matching in confidence order; `eligible(scene, index)` selects the predictions and
// `is_truth(scene, t)` the truth instances of one AP computation. Returns TP / FP flags in rank
// order (ignored predictions dropped), the truth count, and the IoUs of the true positives.
template <typename Eligible, typename IsTruth>
std::vector<bool> MatchRanked(const std::vector<SceneTruth>& truths,
                              const std::vector<std::vector<Overlap>>& overlaps,
                              const std::vector<RankedPrediction>& ranked, double threshold,
                              Eligible eligible, IsTruth is_truth, int* num_truth,
                              std::vector<double>* matched_ious) {
  *num_truth = 0;
  std::vector<std::vector<bool>> taken(truths.size());
  for (size_t s = 0; s < truths.size(); ++s) {
    taken[s].assign(truths[s].instances.size(), false);
    for (size_t t = 0; t < truths[s].instances.size(); ++t) {
      *num_truth += is_truth(static_cast<int>(s), static_cast<int>(t)) ? 1 : 0;
    }
  }
  std::vector<bool> flags;
  for (const RankedPrediction& p : ranked) {
    if (!eligible(p.scene, p.index)) continue;
    const Overlap& overlap = overlaps[p.scene][p.index];
    int best = -1;
    double best_iou = threshold;
    for (const auto& [t, iou] : overlap.ious) {
      if (iou >= best_iou && !taken[p.scene][t] && is_truth(p.scene, t)) {
        best = t;
        best_iou = iou;
      }
    }
    bool ignored = overlap.unannotated_share > 0.5;
    for (const auto& [t, iou] : overlap.ious) {
      const TruthInstance& truth = truths[p.scene].instances[t];
      ignored = ignored || (iou >= threshold && !truth.synset.empty() && !truth.by_id);
    }
    if (best >= 0) {
      taken[p.scene][best] = true;
      flags.push_back(true);
      if (matched_ious != nullptr) matched_ious->push_back(best_iou);
    } else if (!ignored) {
      flags.push_back(false);
    }
  }
  return flags;
}

// A degraded copy of an instance's points, as scans degrade objects: dark patches (10 cm cells
// dropped with probability 0.25) and, half of the time, a vertical cut that removes up to 30% of
// the object along a random horizontal direction (occlusion). Ascending indices.
std::vector<int> AugmentInstance(const Points& points, const std::vector<int>& vertices, Rng* rng) {
  constexpr double kCell = 0.1;
  const double angle = rng->Uniform(0.0, 2.0 * M_PI);
  const Eigen::Vector2f direction(static_cast<float>(std::cos(angle)),
                                  static_cast<float>(std::sin(angle)));
  float lo = 1e30f, hi = -1e30f;
  for (int v : vertices) {
    const float s = direction.dot(points[v].head<2>());
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  const bool cut = rng->Bernoulli(0.5);
  const float limit = hi - static_cast<float>(rng->Uniform(0.0, 0.3)) * (hi - lo);
  const uint64_t salt = rng->NextU64();
  std::vector<int> out;
  for (int v : vertices) {
    if (cut && direction.dot(points[v].head<2>()) > limit) continue;
    const Vector3f& p = points[v];
    const uint64_t cell =
        MixBits(salt ^ (static_cast<uint64_t>(std::floor(p.x() / kCell)) * 73856093u) ^
                (static_cast<uint64_t>(std::floor(p.y() / kCell)) * 19349663u) ^
                (static_cast<uint64_t>(std::floor(p.z() / kCell)) * 83492791u));
    if ((cell % 1000) < 250) continue;
    out.push_back(v);
  }
  return out;
}

}  // namespace

SceneTruth MakeSceneTruth(const ScanNetScene& scene, const ScanAnnotation& annotation) {
  SceneTruth truth;
  truth.scene_id = scene.scene_id;
  truth.num_vertices = static_cast<int>(scene.mesh.NumVertices());
  std::map<int, std::string> synset_of_id;
  for (const AlignedModel& model : annotation.aligned_models) {
    if (model.scannet_instance_id >= 0) synset_of_id[model.scannet_instance_id] = model.catid_cad;
  }
  const ScanInstances& instances = scene.instances;
  std::vector<int> truth_of_instance(instances.instances.size(), -1);
  for (size_t i = 0; i < instances.instances.size(); ++i) {
    const ScanInstance& instance = instances.instances[i];
    if (instance.nostuff_index < 0) continue;
    truth_of_instance[i] = static_cast<int>(truth.instances.size());
    TruthInstance t;
    t.label = instance.label;
    const auto it = synset_of_id.find(instance.nostuff_index);
    if (it != synset_of_id.end()) t.synset = it->second;
    truth.instances.push_back(std::move(t));
  }
  truth.unannotated.assign(truth.num_vertices, true);
  if (!instances.vertex_instance.empty()) {
    CAOA_CHECK_EQ(static_cast<int>(instances.vertex_instance.size()), truth.num_vertices);
    for (int v = 0; v < truth.num_vertices; ++v) {
      const int instance = instances.vertex_instance[v];
      if (instance < 0) continue;
      truth.unannotated[v] = false;
      const int t = truth_of_instance[instance];
      if (t >= 0) truth.instances[t].vertices.push_back(v);
    }
  }
  truth.instances.erase(std::remove_if(truth.instances.begin(), truth.instances.end(),
                                       [](const TruthInstance& t) { return t.vertices.empty(); }),
                        truth.instances.end());

  // Models without an instance id: the nearest free instance of an agreeing label.
  std::vector<Eigen::Vector3d> centers(truth.instances.size());
  for (size_t t = 0; t < truth.instances.size(); ++t) {
    Aabb box;
    for (int v : truth.instances[t].vertices) box.Extend(scene.mesh.vertices[v]);
    centers[t] = box.Center().cast<double>();
  }
  const Eigen::Matrix4d scan_from_world = annotation.world_from_scan.Matrix().inverse();
  for (const AlignedModel& model : annotation.aligned_models) {
    if (model.scannet_instance_id >= 0) continue;
    const Eigen::Matrix4d scan_from_cad = scan_from_world * model.world_from_cad.Matrix();
    const Eigen::Vector3d center = (scan_from_cad * model.center.homogeneous()).head<3>();
    const double reach = (scan_from_cad.topLeftCorner<3, 3>() * model.bbox).norm();
    int best = -1;
    double best_distance = std::max(reach, 0.2);
    for (size_t t = 0; t < truth.instances.size(); ++t) {
      TruthInstance& instance = truth.instances[t];
      if (!instance.synset.empty() || !LabelAgreesWithSynset(instance.label, model.catid_cad)) {
        continue;
      }
      const double distance = (centers[t] - center).norm();
      if (distance <= best_distance) {
        best_distance = distance;
        best = static_cast<int>(t);
      }
    }
    if (best >= 0) {
      truth.instances[best].synset = model.catid_cad;
      truth.instances[best].by_id = false;
    }
  }
  return truth;
}

void SegmenterTrainOptions::Check() const {
  CAOA_CHECK_INPUT(!world_dir.empty(), "--train-world", "the training world folder is required");
  CAOA_CHECK_INPUT(max_scenes >= 0, "max_scenes", "must be >= 0");
  CAOA_CHECK_INPUT(first_scene >= 0, "first_scene", "must be >= 0");
  CAOA_CHECK_INPUT(label_iou > 0 && label_iou <= 1, "label_iou", "must be in (0, 1]");
  CAOA_CHECK_INPUT(augment_copies >= 0 && augment_copies <= 100, "augment_copies",
                   "must be in [0, 100]");
  CAOA_CHECK_INPUT(num_threads >= 1, "num_threads", "must be >= 1");
  segmenter.Check();
  forest.Check();
}

void SegmenterEvalOptions::Check() const {
  CAOA_CHECK_INPUT(!world_dir.empty(), "--val-world", "the evaluation world folder is required");
  CAOA_CHECK_INPUT(max_scenes >= 0, "max_scenes", "must be >= 0");
  CAOA_CHECK_INPUT(first_scene >= 0, "first_scene", "must be >= 0");
  CAOA_CHECK_INPUT(iou_threshold > 0 && iou_threshold <= 1, "iou_threshold", "must be in (0, 1]");
  CAOA_CHECK_INPUT(num_threads >= 1, "num_threads", "must be >= 1");
}

InstanceSegmenter TrainSegmenter(const SegmenterTrainOptions& options,
                                 SegmenterTrainReport* report) {
  options.Check();
  const Timer total_timer;
  const std::vector<ScanAnnotation> scans =
      WorldAnnotations(options.world_dir, options.first_scene, options.max_scenes);
  std::set<std::string> synsets;
  for (const ScanAnnotation& scan : scans) {
    for (const AlignedModel& model : scan.aligned_models) synsets.insert(model.catid_cad);
  }
  std::vector<std::string> classes = {""};
  classes.insert(classes.end(), synsets.begin(), synsets.end());
  std::map<std::string, int> class_index;
  for (size_t c = 0; c < classes.size(); ++c) class_index[classes[c]] = static_cast<int>(c);

  const int num_scenes = static_cast<int>(scans.size());
  ForestOptions forest_options = options.forest;
  forest_options.seed = options.seed;
  forest_options.num_threads = options.num_threads;
  std::mutex progress_mutex;
  const Timer feature_timer;

  // Pass 1: the support-split classifier, on the candidates of the proposals' clusters. A
  // candidate is a separate object when its upper part's dominant truth instance differs from
  // the lower part's (vertices without any truth count as one unknown object; candidates whose
  // parts are both unknown are not used).
  RandomForest split_forest;
  int split_samples = 0, split_positives = 0;
  if (options.segmenter.split_supported) {
    std::vector<std::vector<std::vector<float>>> scene_features(num_scenes);
    std::vector<std::vector<int>> scene_labels(num_scenes);
    Progress progress("segmenter split candidates", num_scenes);
    ParallelFor(num_scenes, options.num_threads, [&](int k) {
      const ScanNetScene scene = ReadWorldScene(options.world_dir, scans[k].id_scan);
      const SceneTruth truth = MakeSceneTruth(scene, scans[k]);
      const std::vector<int> truth_of = TruthOfVertex(truth);
      const Points& points = scene.mesh.vertices;
      const ClusterProposals proposals =
          ProposeClusters(points, SegmentationOf(scene), options.segmenter);
      auto dominant = [&](const std::vector<int>& vertices) {
        std::map<int, int> count;  // Truth instance, -2 unannotated, -3 stuff.
        for (int v : vertices) {
          ++count[truth_of[v] >= 0 ? truth_of[v] : truth.unannotated[v] ? -2 : -3];
        }
        return std::max_element(count.begin(), count.end(),
                                [](const auto& a, const auto& b) { return a.second < b.second; })
            ->first;
      };
      for (const std::vector<int>& cluster : proposals.clusters) {
        for (const SupportSplitCandidate& candidate :
             FindSupportSplits(points, proposals.normals, proposals.structure, cluster,
                               options.segmenter.split)) {
          const int upper = dominant(candidate.upper), lower = dominant(candidate.lower);
          if (upper == -2 && lower == -2) continue;
          scene_features[k].push_back(candidate.features);
          scene_labels[k].push_back(upper != lower ? 1 : 0);
        }
      }
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress.Advance();
    });
    progress.Finish();
    std::vector<std::vector<float>> features;
    std::vector<int> labels;
    for (int k = 0; k < num_scenes; ++k) {
      features.insert(features.end(), scene_features[k].begin(), scene_features[k].end());
      labels.insert(labels.end(), scene_labels[k].begin(), scene_labels[k].end());
    }
    split_samples = static_cast<int>(labels.size());
    split_positives = static_cast<int>(std::count(labels.begin(), labels.end(), 1));
    if (split_positives > 0 && split_positives < split_samples) {
      split_forest = RandomForest::Train(features, labels, 2, forest_options);
    } else {
      LOG(WARNING) << "support splits: " << split_samples << " candidates, " << split_positives
                   << " separate objects: no split classifier trained";
    }
  }

  // Pass 2: the category classifier, on the clusters after the splits.
  std::vector<std::vector<std::vector<float>>> scene_features(num_scenes);
  std::vector<std::vector<int>> scene_labels(num_scenes);
  Progress progress("segmenter features", num_scenes);
  ParallelFor(num_scenes, options.num_threads, [&](int k) {
    const ScanNetScene scene = ReadWorldScene(options.world_dir, scans[k].id_scan);
    const SceneTruth truth = MakeSceneTruth(scene, scans[k]);
    const std::vector<int> truth_of = TruthOfVertex(truth);
    const Points& points = scene.mesh.vertices;
    ClusterProposals proposals = ProposeClusters(points, SegmentationOf(scene), options.segmenter);
    if (!split_forest.empty()) {
      proposals.clusters =
          SplitSupportedObjects(points, proposals, split_forest, options.segmenter);
    }
    Rng rng(DeriveSeed(options.seed, "caoa/segment/augment", k));
    auto add = [&](const std::vector<int>& vertices, int label) {
      scene_features[k].push_back(
          ClusterFeatures(points, proposals.normals, vertices, proposals.structure));
      scene_labels[k].push_back(label);
    };
    for (const std::vector<int>& cluster : proposals.clusters) {
      const Overlap overlap = ComputeOverlap(cluster, truth, truth_of);
      if (overlap.unannotated_share > 0.5) continue;  // An object of unknown category.
      const bool matched = overlap.best >= 0 && overlap.best_iou >= options.label_iou;
      add(cluster, matched ? class_index.at(truth.instances[overlap.best].synset) : 0);
    }
    if (options.add_truth_instances) {
      for (const TruthInstance& t : truth.instances) {
        std::vector<int> kept;
        for (int v : t.vertices) {
          if (proposals.structure.point_class[v] == PointClass::kObject) kept.push_back(v);
        }
        if (static_cast<int>(kept.size()) < options.segmenter.min_cluster_points) continue;
        add(kept, class_index.at(t.synset));
        for (int copy = 0; copy < options.augment_copies; ++copy) {
          const std::vector<int> augmented = AugmentInstance(points, kept, &rng);
          if (static_cast<int>(augmented.size()) >= options.segmenter.min_cluster_points) {
            add(augmented, class_index.at(t.synset));
          }
        }
      }
    }
    std::lock_guard<std::mutex> lock(progress_mutex);
    progress.Advance();
  });
  progress.Finish();
  const double feature_seconds = feature_timer.ElapsedSeconds();

  std::vector<std::vector<float>> features;
  std::vector<int> labels;
  for (int k = 0; k < num_scenes; ++k) {
    features.insert(features.end(), scene_features[k].begin(), scene_features[k].end());
    labels.insert(labels.end(), scene_labels[k].begin(), scene_labels[k].end());
  }
  CAOA_CHECK_INPUT(!features.empty(), options.world_dir, "no training clusters in the world");
  const Timer forest_timer;
  RandomForest forest =
      RandomForest::Train(features, labels, static_cast<int>(classes.size()), forest_options);
  if (report != nullptr) {
    report->scenes = num_scenes;
    report->samples = static_cast<int>(features.size());
    report->samples_per_class.clear();
    for (int label : labels) ++report->samples_per_class[label == 0 ? "none" : classes[label]];
    report->split_samples = split_samples;
    report->split_positives = split_positives;
    report->feature_seconds = feature_seconds;
    report->forest_seconds = forest_timer.ElapsedSeconds();
    report->seconds = total_timer.ElapsedSeconds();
    report->forest_nodes = forest.num_nodes() + split_forest.num_nodes();
  }
  LOG(INFO) << "segmenter trained on " << features.size() << " clusters of " << num_scenes
            << " scenes (" << classes.size() - 1 << " synsets + none), " << forest.num_nodes()
            << " forest nodes";
  return InstanceSegmenter(options.segmenter, std::move(classes), std::move(forest),
                           std::move(split_forest));
}

SegmentationMetrics ScoreSegmentation(const std::vector<SceneTruth>& truths,
                                      const std::vector<std::vector<SegmentedInstance>>& instances,
                                      double iou_threshold) {
  CAOA_CHECK_EQ(truths.size(), instances.size());
  CAOA_CHECK(iou_threshold > 0 && iou_threshold <= 1);
  SegmentationMetrics metrics;
  metrics.iou_threshold = iou_threshold;
  metrics.scenes = static_cast<int>(truths.size());
  std::vector<std::vector<Overlap>> overlaps(truths.size());
  std::vector<RankedPrediction> ranked;
  // Per benchmark class: truth count, matched clusters, correct ones, proposals found.
  std::map<BenchmarkClass, int> truth_count, matched_count, correct_count, prediction_count;
  int correct = 0, correct_class = 0, correct_top3 = 0;
  for (size_t s = 0; s < truths.size(); ++s) {
    const SceneTruth& truth = truths[s];
    const std::vector<int> truth_of = TruthOfVertex(truth);
    for (const TruthInstance& t : truth.instances) {
      if (t.synset.empty() || !t.by_id) continue;
      ++metrics.truth_instances;
      ++truth_count[BenchmarkClassOfSynset(t.synset)];
    }
    metrics.clusters += static_cast<int>(instances[s].size());
    for (size_t i = 0; i < instances[s].size(); ++i) {
      const SegmentedInstance& instance = instances[s][i];
      overlaps[s].push_back(ComputeOverlap(instance.vertices, truth, truth_of));
      const Overlap& overlap = overlaps[s].back();
      if (!instance.synset.empty()) {
        ++metrics.predictions;
        ++prediction_count[BenchmarkClassOfSynset(instance.synset)];
        ranked.push_back({instance.confidence, static_cast<int>(s), static_cast<int>(i)});
      }
      // Category accuracy: at IoU >= 0.5 a cluster overlaps at most one truth instance so.
      if (overlap.best >= 0 && overlap.best_iou >= iou_threshold &&
          !truth.instances[overlap.best].synset.empty() && truth.instances[overlap.best].by_id) {
        const std::string& truth_synset = truth.instances[overlap.best].synset;
        const BenchmarkClass truth_class = BenchmarkClassOfSynset(truth_synset);
        ++metrics.matched_clusters;
        ++matched_count[truth_class];
        correct += instance.synset == truth_synset ? 1 : 0;
        ++metrics.confusion[truth_synset][instance.synset.empty() ? "none" : instance.synset];
        const size_t top = std::min<size_t>(3, instance.ranked_synsets.size());
        correct_top3 += std::any_of(instance.ranked_synsets.begin(),
                                    instance.ranked_synsets.begin() + top,
                                    [&](const auto& ranked) { return ranked.first == truth_synset; })
                            ? 1
                            : 0;
        const bool class_ok =
            !instance.synset.empty() && BenchmarkClassOfSynset(instance.synset) == truth_class;
        correct_class += class_ok ? 1 : 0;
        correct_count[truth_class] += class_ok ? 1 : 0;
      }
    }
  }
  std::sort(ranked.begin(), ranked.end(), [](const RankedPrediction& a, const RankedPrediction& b) {
    if (a.confidence != b.confidence) return a.confidence > b.confidence;
    if (a.scene != b.scene) return a.scene < b.scene;
    return a.index < b.index;
  });
  auto any_prediction = [](int, int) { return true; };
  auto cad_truth = [&truths](int s, int t) {
    return !truths[s].instances[t].synset.empty() && truths[s].instances[t].by_id;
  };
  int num_truth = 0;
  std::vector<double> matched_ious;
  const std::vector<bool> flags = MatchRanked(truths, overlaps, ranked, iou_threshold,
                                              any_prediction, cad_truth, &num_truth, &matched_ious);
  metrics.ap_agnostic = AveragePrecision(flags, num_truth);
  metrics.matched = static_cast<int>(matched_ious.size());
  for (double iou : matched_ious) metrics.mean_iou_matched += iou / matched_ious.size();
  const int tp = static_cast<int>(std::count(flags.begin(), flags.end(), true));
  metrics.precision_at_threshold = flags.empty() ? 0.0 : static_cast<double>(tp) / flags.size();
  metrics.recall_at_threshold = num_truth > 0 ? static_cast<double>(tp) / num_truth : 0.0;
  metrics.category_accuracy =
      metrics.matched_clusters > 0 ? static_cast<double>(correct) / metrics.matched_clusters : 0.0;
  metrics.top3_accuracy = metrics.matched_clusters > 0
                              ? static_cast<double>(correct_top3) / metrics.matched_clusters
                              : 0.0;
  // Proposal recall: the CAD truth instances that are the best overlap of some cluster at the
  // threshold (each counted once: below IoU 0.5 several clusters may reach one instance).
  // Truth instances without such a cluster, by what became of their vertices: mostly in one cluster that holds much else too (merged),
  // mostly in several clusters (split), or mostly in none (lost: taken for structure, or in
  // clusters too small to keep).
  int found_truth = 0;
  std::map<BenchmarkClass, int> found_count;
  for (size_t s = 0; s < truths.size(); ++s) {
    const size_t num_truth_instances = truths[s].instances.size();
    std::vector<bool> found(num_truth_instances, false);
    std::vector<int> best_shared(num_truth_instances, 0), total_shared(num_truth_instances, 0);
    for (const Overlap& overlap : overlaps[s]) {
      if (overlap.best >= 0 && overlap.best_iou >= iou_threshold) found[overlap.best] = true;
      for (const auto& [t, count] : overlap.shared) {
        best_shared[t] = std::max(best_shared[t], count);
        total_shared[t] += count;
      }
    }
    for (size_t t = 0; t < num_truth_instances; ++t) {
      const TruthInstance& truth = truths[s].instances[t];
      if (truth.synset.empty() || !truth.by_id) continue;
      if (found[t]) {
        ++found_truth;
        ++found_count[BenchmarkClassOfSynset(truth.synset)];
        continue;
      }
      const double half = 0.5 * truth.vertices.size();
      const char* fate = best_shared[t] >= half    ? "missed:merged"
                         : total_shared[t] >= half ? "missed:split"
                                                   : "missed:lost";
      ++metrics.confusion[truth.synset][fate];
    }
  }
  metrics.proposal_recall = num_truth > 0 ? static_cast<double>(found_truth) / num_truth : 0.0;
  metrics.benchmark_class_accuracy =
      metrics.matched_clusters > 0 ? static_cast<double>(correct_class) / metrics.matched_clusters
                                   : 0.0;

  double ap_sum = 0.0;
  int ap_classes = 0;
  for (BenchmarkClass c : AllBenchmarkClasses()) {
    if (truth_count[c] == 0 && prediction_count[c] == 0) continue;
    auto of_class = [&](int s, int i) {
      return BenchmarkClassOfSynset(instances[s][i].synset) == c;
    };
    auto truth_of_class = [&](int s, int t) {
      const TruthInstance& truth = truths[s].instances[t];
      return !truth.synset.empty() && truth.by_id && BenchmarkClassOfSynset(truth.synset) == c;
    };
    int class_truth = 0;
    const std::vector<bool> class_flags = MatchRanked(
        truths, overlaps, ranked, iou_threshold, of_class, truth_of_class, &class_truth, nullptr);
    SegmentationMetrics::PerClass& per = metrics.per_class[BenchmarkClassName(c)];
    per.truth = class_truth;
    per.predictions = prediction_count[c];
    per.ap = AveragePrecision(class_flags, class_truth);
    per.proposal_recall =
        class_truth > 0 ? static_cast<double>(found_count[c]) / class_truth : 0.0;
    per.accuracy =
        matched_count[c] > 0 ? static_cast<double>(correct_count[c]) / matched_count[c] : 0.0;
    if (class_truth > 0) {
      ap_sum += per.ap;
      ++ap_classes;
    }
  }
  metrics.ap_class = ap_classes > 0 ? ap_sum / ap_classes : 0.0;
  return metrics;
}

SegmentationMetrics EvaluateSegmenter(const InstanceSegmenter& segmenter,
                                      const SegmenterEvalOptions& options) {
  options.Check();
  const std::vector<ScanAnnotation> scans =
      WorldAnnotations(options.world_dir, options.first_scene, options.max_scenes);
  const int num_scenes = static_cast<int>(scans.size());
  std::vector<SceneTruth> truths(num_scenes);
  std::vector<std::vector<SegmentedInstance>> instances(num_scenes);
  std::vector<double> seconds(num_scenes, 0.0);
  Progress progress("segmenter evaluation", num_scenes);
  std::mutex progress_mutex;
  ParallelFor(num_scenes, options.num_threads, [&](int k) {
    const ScanNetScene scene = ReadWorldScene(options.world_dir, scans[k].id_scan);
    truths[k] = MakeSceneTruth(scene, scans[k]);
    const Timer timer;
    instances[k] = segmenter.Segment(
        scene.mesh.vertices, options.use_over_segmentation ? SegmentationOf(scene) : nullptr);
    seconds[k] = timer.ElapsedSeconds();
    std::lock_guard<std::mutex> lock(progress_mutex);
    progress.Advance();
  });
  progress.Finish();
  SegmentationMetrics metrics = ScoreSegmentation(truths, instances, options.iou_threshold);
  if (num_scenes > 0) {
    for (double s : seconds) metrics.mean_seconds_per_scene += s / num_scenes;
    std::vector<double> sorted = seconds;
    std::sort(sorted.begin(), sorted.end());
    metrics.median_seconds_per_scene = sorted[sorted.size() / 2];
  }
  return metrics;
}

std::string SegmentationMetrics::ToJson() const {
  Json json = {{"scenes", scenes},
               {"truth_instances", truth_instances},
               {"clusters", clusters},
               {"predictions", predictions},
               {"ap50_class_agnostic", ap_agnostic},
               {"ap50_class_aware", ap_class},
               {"mean_iou_matched", mean_iou_matched},
               {"matched", matched},
               {"category_accuracy", category_accuracy},
               {"benchmark_class_accuracy", benchmark_class_accuracy},
               {"matched_clusters", matched_clusters},
               {"proposal_recall", proposal_recall},
               {"precision_at_threshold", precision_at_threshold},
               {"recall_at_threshold", recall_at_threshold},
               {"mean_seconds_per_scene", mean_seconds_per_scene},
               {"median_seconds_per_scene", median_seconds_per_scene},
               {"mean_cpu_seconds_per_scene", mean_cpu_seconds_per_scene},
               {"iou_threshold", iou_threshold}};
  Json classes = Json::object();
  for (const auto& [name, c] : per_class) {
    classes[name] = {{"truth", c.truth},
                     {"predictions", c.predictions},
                     {"ap50", c.ap},
                     {"proposal_recall", c.proposal_recall},
                     {"accuracy", c.accuracy}};
  }
  json["per_class"] = classes;
  json["top3_accuracy"] = top3_accuracy;
  json["confusion"] = confusion;
  return json.dump(1);
}

std::vector<std::pair<std::pair<std::string, std::string>, int>>
SegmentationMetrics::TopConfusions(size_t count) const {
  std::vector<std::pair<std::pair<std::string, std::string>, int>> errors;
  for (const auto& [truth, row] : confusion) {
    for (const auto& [predicted, n] : row) {
      if (predicted != truth) errors.push_back({{truth, predicted}, n});
    }
  }
  std::stable_sort(errors.begin(), errors.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  if (errors.size() > count) errors.resize(count);
  return errors;
}

std::string SegmentationMetrics::Summary() const {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof(line),
                "%d scenes, %d truth instances with a CAD annotation, %d clusters, %d predictions "
                "(clusters with a CAD category)\n",
                scenes, truth_instances, clusters, predictions);
  out << line;
  std::snprintf(line, sizeof(line),
                "AP@%.2g: class-agnostic %.3f, class-aware %.3f (mean of the benchmark classes)\n",
                iou_threshold, ap_agnostic, ap_class);
  out << line;
  std::snprintf(line, sizeof(line),
                "at IoU %.2g: precision %.3f, recall %.3f, mean IoU of the %d matched %.3f; "
                "proposal recall %.3f\n",
                iou_threshold, precision_at_threshold, recall_at_threshold, matched, mean_iou_matched,
                proposal_recall);
  out << line;
  std::snprintf(line, sizeof(line),
                "category accuracy of the %d matched clusters: synset %.3f, benchmark class "
                "%.3f\n",
                matched_clusters, category_accuracy, benchmark_class_accuracy);
  out << line;
  std::snprintf(line, sizeof(line), "truth synset among the three most probable: %.3f\n",
                top3_accuracy);
  out << line;
  out << "most frequent errors (truth -> cluster's synset, none, or missed:merged|split|lost):";
  for (const auto& [pair, n] : TopConfusions(12)) {
    out << " " << pair.first << "->" << pair.second << " " << n << ";";
  }
  out << "\n";
  std::snprintf(line, sizeof(line), "segmentation time per scene: mean %.3f s, median %.3f s\n",
                mean_seconds_per_scene, median_seconds_per_scene);
  out << line;
  if (mean_cpu_seconds_per_scene > 0.0) {
    std::snprintf(line, sizeof(line), "segmentation CPU time per scene: mean %.3f s\n",
                  mean_cpu_seconds_per_scene);
    out << line;
  }
  out << "class       truth  pred   AP50   proposal-recall  accuracy\n";
  for (const auto& [name, c] : per_class) {
    std::snprintf(line, sizeof(line), "%-10s %6d %5d  %.3f  %.3f            %.3f\n", name.c_str(),
                  c.truth, c.predictions, c.ap, c.proposal_recall, c.accuracy);
    out << line;
  }
  return out.str();
}

}  // namespace caoa
