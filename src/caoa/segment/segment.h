// The built-in 3D instance segmenter, so that `caoa align` runs on a bare scan (the CAOA paper
// takes its instance masks from an off-the-shelf 3D segmenter; external masks in the ScanNet
// benchmark format are read by io/instance_masks.h).
//
//   1. structure removal: floor, walls and ceiling by constrained RANSAC (structure.h);
//   2. clustering: Euclidean connected components of the remaining points (radius on a k-d tree),
//      with the scan's over-segmentation (`_vh_clean_2.0.010000.segs.json`) when given: a
//      segment is one unit, and segments that are mostly structure are dropped;
//   3. classification: a random forest (forest.h) on shape features (features.h) gives each
//      cluster a CAD category (a ShapeNet synset) or "none" (clutter: books, cups, pillows; and
//      fragments or merges that are no single object);
//   4. fragments classified "none" that lie below an object cluster in its footprint (chair legs
//      cut off at the unobserved underside of the seat) or touch it inside its footprint join it.
//
// The trained model is one small JSON file holding the options of steps 1-4, the class list, the
// feature names and the forest. Training reads a folder of ScanNet-layout scans with
// S2C-Completion annotations (a simulated world: <world>/scans, <world>/s2c_completion).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "caoa/geometry/types.h"
#include "caoa/io/instance_masks.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/segment/forest.h"
#include "caoa/segment/split.h"
#include "caoa/segment/structure.h"

namespace caoa {

struct SegmenterOptions {
  StructureOptions structure;
  int normal_neighbors = 16;  // Points of the PCA normal estimate.
  // Object points closer than this are connected. The simulated placement keeps objects at
  // least 3 cm apart (box to box) and meshes have about 2.5 cm vertex spacing.
  double cluster_radius_m = 0.04;
  // Clusters with fewer points are dropped (S2C annotations need 40 observed vertices).
  int min_cluster_points = 40;
  // With an over-segmentation: each segment is one unit of the clustering, and a segment with
  // more than `segment_structure_share` of its points on the structure is structure entirely.
  bool use_over_segmentation = true;
  double segment_structure_share = 0.5;
  // A cluster lying under another (most of its top points have points of the other within
  // stack_gap_m above them) joins it: table legs and desk pedestals whose connection to the top,
  // the unobserved underside, is missing from the scan. A stool under a table stays apart (its
  // top is farther below the table top than the gap).
  bool merge_stacked = true;
  double stack_gap_m = 0.12;
  double stack_covered_share = 0.7;
  // Objects standing on others (split.h): candidates whose split probability (the model's
  // split classifier) is at least split_threshold become clusters of their own.
  bool split_supported = true;
  SupportSplitOptions split;
  double split_threshold = 0.5;
  // Step 4: fragments classified as no CAD object join an object cluster: one they lie entirely
  // below (at most absorb_below_gap_m) within its footprint grown by absorb_below_margin_m, or
  // one whose footprint grown by absorb_margin_m holds them, no higher than its top, within
  // absorb_radius_m of its points.
  bool absorb_fragments = true;
  double absorb_below_gap_m = 0.3;
  double absorb_below_margin_m = 0.12;
  double absorb_radius_m = 0.08;
  double absorb_margin_m = 0.05;
  void Check() const;  // Throws InputError.
};

struct SegmentedInstance {
  std::vector<int> vertices;  // Ascending indices into the scan's vertices.
  std::string synset;         // ShapeNet synset of the CAD category; "" = none (no CAD model).
  double confidence = 0.0;    // The classifier's probability of `synset` (or of none).
  // Every CAD class by falling probability (synset, probability), "none" left out: the runners-up
  // let `caoa align` consider a second category when the classifier hesitates.
  std::vector<std::pair<std::string, double>> ranked_synsets;
};

// Step 4: a cluster the classifier takes for no CAD object joins an object cluster (at least as
// large) that it belongs to by its place: entirely below it within absorb_below_gap_m and inside
// its footprint grown by absorb_below_margin_m (the legs and swivel bases of chairs, whose
// connection to the seat, its unobserved underside, is missing: on the val world 15% of the
// chairs' vertices were in such fragments), or inside its footprint grown by absorb_margin_m, no
// higher than its top and within absorb_radius_m of its points (armrests, side parts). The
// closest such object takes it and keeps its class. The result is ordered by smallest vertex.
std::vector<SegmentedInstance> AbsorbFragments(const Points& points,
                                               std::vector<SegmentedInstance> instances,
                                               const SegmenterOptions& options);

// Steps 1 and 2: the clusters (each ascending, at least min_cluster_points; clusters ordered by
// their smallest vertex), and what they were computed from.
struct ClusterProposals {
  Points normals;
  StructureResult structure;
  std::vector<std::vector<int>> clusters;
};
// `over_segmentation` may be null (and is ignored unless options.use_over_segmentation); when
// given, it must have one entry per point (else InputError naming the scene).
ClusterProposals ProposeClusters(const Points& scan_vertices, const Segmentation* over_segmentation,
                                 const SegmenterOptions& options);

// The proposals' clusters with the supported objects that `split_forest` (2 classes: same
// object, separate object) accepts split off, ordered by their smallest vertex. Clusters smaller
// than min_cluster_points after the split are dropped.
std::vector<std::vector<int>> SplitSupportedObjects(const Points& scan_vertices,
                                                    const ClusterProposals& proposals,
                                                    const RandomForest& split_forest,
                                                    const SegmenterOptions& options);

class InstanceSegmenter {
 public:
  // classes[0] must be "" (none); the others are synsets. The forest must have classes.size()
  // classes and ClusterFeatureNames().size() features; the split forest (may be empty: no
  // splits) 2 classes and SupportSplitFeatureNames().size() features.
  InstanceSegmenter(SegmenterOptions options, std::vector<std::string> classes, RandomForest forest,
                    RandomForest split_forest = RandomForest());

  // Throws InputError(path, reason) when the file is missing or malformed (not JSON, wrong
  // format tag, missing fields, feature names that differ from this build's, a bad forest).
  static InstanceSegmenter Load(const std::string& path);
  void Save(const std::string& path) const;  // Atomic.

  // Every cluster of the scan with its category; "none" clusters included (synset ""), so that
  // callers can see all that was found. Deterministic.
  std::vector<SegmentedInstance> Segment(const Points& scan_vertices,
                                         const Segmentation* over_segmentation) const;
  // Class probabilities (aligned with classes()) of one cluster of proposals.
  std::vector<float> Classify(const Points& scan_vertices, const ClusterProposals& proposals,
                              const std::vector<int>& cluster) const;

  const SegmenterOptions& options() const { return options_; }
  const std::vector<std::string>& classes() const { return classes_; }
  const RandomForest& forest() const { return forest_; }
  const RandomForest& split_forest() const { return split_forest_; }

 private:
  SegmenterOptions options_;
  std::vector<std::string> classes_;
  RandomForest forest_;
  RandomForest split_forest_;
};

// NYU40 class id of a synset for the ScanNet instance-prediction format: cabinet 3, bed 4,
// chair 5, sofa 6, table 7, bookshelf 10, bathtub 36, every other synset 39 (otherfurniture).
int Nyu40IdOfSynset(const std::string& synset);
// The instances with a synset (none skipped) as ScanNet predictions, mask files named
// "pred_mask/<scene_id>_<k>.txt", for WriteInstancePredictions.
std::vector<PredictedInstance> ToPredictedInstances(const std::vector<SegmentedInstance>& instances,
                                                    const std::string& scene_id);

// --- Ground truth, training and evaluation -------------------------------------------------

// The ground-truth objects of a scan: every non-stuff instance of its aggregation (ceiling
// included), with the synset of the CAD model annotated on it ("" for clutter and other objects
// without a CAD model).
//
// S2C-Completion leaves about 22% of the annotated models without a scannet_instance_id although
// the object often has an instance (the current simulator keeps every observed instance). Such a
// model is resolved to the instance without an id whose raw label agrees with the synset
// (LabelAgreesWithSynset) and whose box centre is nearest to the model's box centre, within the
// model's half diagonal; that instance gets the synset with by_id = false. Training uses both
// kinds; evaluation scores against the by_id instances (the instances "with a CAD annotation")
// and treats the others as ignored (a prediction on one is neither a true nor a false positive).
struct TruthInstance {
  std::vector<int> vertices;  // Ascending.
  std::string synset;
  bool by_id = true;  // Synset from scannet_instance_id (false: resolved as above).
  std::string label;  // Raw ScanNet label of the instance.
};
struct SceneTruth {
  std::string scene_id;
  int num_vertices = 0;
  std::vector<TruthInstance> instances;
  // Vertices in no ground-truth group (unannotated: ScanNet's evaluation ignores predictions
  // lying mostly there). In worlds of the first simulator these were the objects left without a
  // ScanNet instance; now only the few vertices far from every true surface.
  std::vector<bool> unannotated;
};
SceneTruth MakeSceneTruth(const ScanNetScene& scene, const ScanAnnotation& annotation);

// A world on disk: <world>/scans/<scene>/ and <world>/s2c_completion/per_scene/*.json.
struct SegmenterTrainOptions {
  std::string world_dir;
  // The annotated scenes in file-name order from first_scene on, at most max_scenes (0: all).
  int first_scene = 0;
  int max_scenes = 0;
  SegmenterOptions segmenter;
  ForestOptions forest;
  // A cluster is labelled with the category of the truth instance it overlaps with IoU >= this,
  // otherwise none; clusters lying mostly (> 50%) on unannotated vertices are not used.
  double label_iou = 0.5;
  // Also train on every truth instance itself (its object points after structure removal).
  bool add_truth_instances = true;
  // ... and this many degraded copies of each (dark patches, an occluding cut), seeded.
  int augment_copies = 3;
  int num_threads = 1;  // Scenes and trees in parallel; the result does not depend on it.
  uint64_t seed = 1;    // Seeds the forest (forest.seed is overwritten).
  void Check() const;   // Throws InputError.
};

struct SegmenterTrainReport {
  int scenes = 0;
  int samples = 0;
  std::map<std::string, int> samples_per_class;  // Synset ("none" for "") -> samples.
  int split_samples = 0;                         // Support-split candidates (split.h) ...
  int split_positives = 0;                       // ... of which separate objects.
  double feature_seconds = 0.0;                  // Reading, proposals and features.
  double forest_seconds = 0.0;
  double seconds = 0.0;
  size_t forest_nodes = 0;
};

InstanceSegmenter TrainSegmenter(const SegmenterTrainOptions& options,
                                 SegmenterTrainReport* report = nullptr);

struct SegmenterEvalOptions {
  std::string world_dir;
  int first_scene = 0;  // As in SegmenterTrainOptions.
  int max_scenes = 0;
  double iou_threshold = 0.5;
  bool use_over_segmentation = true;  // Pass the scans' segs files to Segment.
  int num_threads = 1;                // Scenes in parallel (timings are per scene, on one thread).
  void Check() const;                 // Throws InputError.
};

// Scores against the truth instances that carry a CAD annotation by id (TruthInstance::by_id). A
// prediction is an instance with a synset; predictions are ranked by confidence over all scenes.
//   ap_agnostic: average precision (all-point interpolated) at IoU >= iou_threshold, greedy
//     matching in confidence order to the unmatched truth instance of highest IoU; an unmatched
//     prediction is not counted as a false positive when more than half of its vertices are
//     unannotated (ScanNet's rule) or when it overlaps a CAD object resolved without an id
//     (by_id false) with IoU >= iou_threshold;
//   ap_class: the same per benchmark class (prediction and truth of the same class, via
//     BenchmarkClassOfSynset), averaged over the classes that have truth instances;
//   mean_iou_matched: mean IoU of the class-agnostic true positives;
//   category_accuracy: over every cluster (none included) matched one-to-one to a truth
//     instance at IoU >= iou_threshold (best IoU first), the share whose synset equals the
//     truth's; benchmark_class_accuracy: the same with benchmark classes;
//   proposal_recall: share of truth instances with a cluster of IoU >= iou_threshold (the upper
//     bound of the recall, whatever the classifier says);
//   top3_accuracy: over the same matched clusters, the share whose truth synset is among the
//     classifier's three most probable CAD synsets (what runner-up categories can recover);
//   confusion: truth synset -> the matched cluster's synset ("none" for no CAD category) ->
//     count, and for truth instances with no cluster of IoU >= iou_threshold "missed:merged"
//     (half of their vertices or more in one cluster), "missed:split" (in several) or
//     "missed:lost" (in none).
struct SegmentationMetrics {
  double iou_threshold = 0.5;  // Of the matches below (ScoreSegmentation's argument).
  int scenes = 0;
  int truth_instances = 0;
  int clusters = 0;
  int predictions = 0;
  double ap_agnostic = 0.0;
  double ap_class = 0.0;
  double mean_iou_matched = 0.0;
  int matched = 0;
  double category_accuracy = 0.0;
  double benchmark_class_accuracy = 0.0;
  int matched_clusters = 0;
  double proposal_recall = 0.0;
  double top3_accuracy = 0.0;
  std::map<std::string, std::map<std::string, int>> confusion;
  double precision_at_threshold = 0.0;  // Share of predictions that are true positives.
  double recall_at_threshold = 0.0;     // Share of truth instances matched by a prediction.
  double mean_seconds_per_scene = 0.0;  // Segment() only (not reading the files).
  double median_seconds_per_scene = 0.0;
  // Process CPU time of Segment() per scene (all threads; 0 when not measured): on a shared
  // machine the wall time above also counts the other jobs' share of the cores.
  double mean_cpu_seconds_per_scene = 0.0;
  struct PerClass {
    int truth = 0;
    int predictions = 0;
    double ap = 0.0;
    double proposal_recall = 0.0;
    double accuracy = 0.0;  // Benchmark class accuracy of its matched clusters.
  };
  std::map<std::string, PerClass> per_class;  // Benchmark class name -> metrics.

  std::string ToJson() const;   // Pretty-printed JSON object.
  std::string Summary() const;  // Human-readable lines.
  // The `count` most frequent errors of `confusion` (truth != predicted), most frequent first.
  std::vector<std::pair<std::pair<std::string, std::string>, int>> TopConfusions(
      size_t count) const;
};

// Scores instances of several scenes (instances[k] belongs to truths[k]).
SegmentationMetrics ScoreSegmentation(const std::vector<SceneTruth>& truths,
                                      const std::vector<std::vector<SegmentedInstance>>& instances,
                                      double iou_threshold = 0.5);

SegmentationMetrics EvaluateSegmenter(const InstanceSegmenter& segmenter,
                                      const SegmenterEvalOptions& options);

}  // namespace caoa
