// `caoa benchmark-scan`: one real annotated scan scored as a full 9-DoF Scan2CAD benchmark scan.
// The scan is aligned as `caoa align` aligns it (SceneAligner, its outputs), the annotation's
// ground truth is written as a benchmark CSV (as `caoa gt-to-csv`), the alignment is scored with
// the benchmark's own rules (EvaluateBenchmark, as `caoa eval`), and every annotated object gets a
// row of a per-object table (Markdown + JSON): its class, annotated and retrieved model, the
// benchmark's three errors against their thresholds, pass / fail, and which mask it got.
//
// Outputs (all written atomically):
//   <out>/align/...                      the `caoa align` outputs (predictions/<scan>.csv,
//                                        scans/<scan>/alignment.json, render.png, PLYs)
//   <out>/ground_truth/<scan>.csv        the annotation as benchmark predictions
//   <out>/ground_truth_render.png        the annotated models posed over the scan (those the
//                                        library holds)
//   <out>/objects.md, <out>/objects.json the per-object table, the class table, the summary
//   <out>/benchmark.json                 `caoa eval --output-json` of the alignment
#pragma once

#include <string>
#include <vector>

#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/io/json.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/pipeline/aligner.h"
#include "caoa/pipeline/cad_pool.h"
#include "caoa/pipeline/scan_objects.h"

namespace caoa {

// How an annotated model was tied to a ScanNet instance of the scan's aggregation.
enum class TruthInstanceRule {
  kNone,         // No instance: no id and the association found none (or no aggregation).
  kInstanceId,   // The annotation's scannet_instance_id (segGroups without wall / floor).
  kAssociation,  // No id; found by dataset/association.h (accepted or ambiguous).
};
const char* TruthInstanceRuleName(TruthInstanceRule rule);  // "none", "id", "association".

// Each annotated model's ScanNet instance: its scannet_instance_id (segGroups without wall and
// floor, the data README's rule), else, for models without an id, the instance that
// dataset/association.h finds for the model's posed mesh (where `library` has it), never an
// instance taken already.
struct TruthInstances {
  std::vector<int> instance_of_model;  // Per model: index into scene.instances.instances, -1 none.
  std::vector<TruthInstanceRule> rule;
  std::vector<bool> ambiguous;  // kAssociation: matched, but not clearly.
};
TruthInstances FindTruthInstances(const ScanNetScene& scene, const ScanAnnotation& annotation,
                                  CadPool& library);

// How the prediction shown for an annotated model was chosen.
enum class PredictionRule {
  kNone,       // No prediction of the scan could be tied to it.
  kBenchmark,  // The benchmark matched this prediction to it (it is aligned).
  kMask,       // The prediction whose mask overlaps the model's instance most (vertex IoU >= 0.1).
  kNearest,    // No instance: the nearest prediction of the same benchmark class within 1 m.
};
const char* PredictionRuleName(PredictionRule rule);  // "none", "benchmark", "mask", "nearest".

struct ScanObjectScore {
  int model_index = 0;                  // In the annotation (and the ground-truth CSV row).
  std::string category;                 // Benchmark class of the annotated model.
  std::string annotated_model;          // "catid_id".
  Symmetry symmetry = Symmetry::kNone;  // Annotated.
  TruthInstanceRule instance_rule = TruthInstanceRule::kNone;
  bool association_ambiguous = false;  // kAssociation: matched, but not clearly (association.h).
  int instance_object_id = -1;         // Aggregation objectId of its instance, -1 none.
  std::string instance_label;          // Raw ScanNet label of that instance.
  bool aligned = false;                // Counted by the benchmark.
  PredictionRule prediction_rule = PredictionRule::kNone;
  int prediction_row = -1;      // 0-based data row of the predicted CSV (= object index).
  std::string retrieved_model;  // "catid_id" of that row.
  bool same_model = false;      // Retrieved == annotated.
  bool scored = false;          // The row is within the scan's appearance counts.
  int mask_instance_id = -1;    // The row's mask: its ObjectAlignment::instance_id.
  double mask_iou = 0.0;        // Vertex IoU of that mask with the model's instance.
  AlignmentErrors errors;       // Of that row against this model (benchmark formulas).
  Eigen::Vector3d scale_ratio = Eigen::Vector3d::Zero();  // Predicted / annotated, per axis.
  bool translation_ok = false, rotation_ok = false, scale_ok = false;
  // All three tests pass with a model of the annotated synset, counted or not.
  bool PoseWithinThresholds() const {
    return translation_ok && rotation_ok && scale_ok &&
           retrieved_model.substr(0, retrieved_model.find('_')) ==
               annotated_model.substr(0, annotated_model.find('_'));
  }
};

struct ScanBenchmarkScore {
  std::string scan_id;
  BenchmarkResult benchmark;             // EvaluateBenchmark of the predicted CSV rows.
  std::vector<ScanObjectScore> objects;  // One per annotated model, in annotation order.
  std::vector<int> unattributed_rows;    // Prediction rows tied to no annotated model.
  int Aligned() const;
};

// Scores `rows` (the scan's predicted CSV, row i = alignment.objects[i]) against `annotation` with
// the benchmark's rules and ties each annotated model to a prediction (PredictionRule). `objects`
// are the masks the alignment used (ScanObject::instance_id = ObjectAlignment::instance_id);
// `library` gives the meshes of the annotated models for the association (box mode without).
// `appearances` are the counts the benchmark applies. Throws InputError when the rows and the
// alignment disagree in number.
ScanBenchmarkScore ScoreScanBenchmark(const ScanNetScene& scene, const ScanAnnotation& annotation,
                                      const CadAppearances& appearances,
                                      const std::vector<PredictionRow>& rows,
                                      const SceneAlignment& alignment, const ScanObjects& objects,
                                      CadPool& library,
                                      const BenchmarkOptions& options = BenchmarkOptions());

// The per-object table, the class table and the totals (Markdown), and the same as JSON.
std::string ScanBenchmarkMarkdown(const ScanBenchmarkScore& score, const std::string& title,
                                  const BenchmarkOptions& options = BenchmarkOptions());
Json ScanBenchmarkJson(const ScanBenchmarkScore& score,
                       const BenchmarkOptions& options = BenchmarkOptions());

enum class ScanBenchmarkMasks { kGroundTruth, kSegmenter };
ScanBenchmarkMasks ParseScanBenchmarkMasks(const std::string& name);  // "gt" | "segmenter".

struct ScanBenchmarkOptions {
  std::string scan;        // ScanNet scene folder (mesh, segs, aggregation).
  std::string annotation;  // S2C-Completion per-scene JSON (or a Scan2CAD full_annotations.json).
  std::string library;     // CAD library root (ShapeNet layout).
  std::string models_dir;  // Weights folder.
  // Restricts retrieval to the scan's counted models, as `caoa align --cad-appearances` (a
  // cad_appearances.json, full_annotations.json or folder of S2C files); "" = open retrieval
  // (every library model of the object's categories). Scoring always uses the annotation's own
  // counts (as `caoa eval` without --appearances; for Scan2CAD's scans these equal
  // cad_appearances.json).
  std::string cad_appearances;
  ScanBenchmarkMasks masks = ScanBenchmarkMasks::kGroundTruth;
  std::string segmenter;  // kSegmenter: the segmenter model file.
  double runner_up_ratio = kDefaultRunnerUpRatio;
  AlignerOptions aligner;  // cache_dir "" = <out>/cache.
  BenchmarkOptions benchmark;
  std::string out_dir;
  void Check() const;  // Throws InputError naming the option or file.
};

struct ScanBenchmarkReport {
  ScanBenchmarkScore score;
  int ground_truth_aligned = 0;  // The ground-truth CSV scored as predictions (a self-check).
  std::string table_path, json_path, render_path, ground_truth_render_path, predictions_csv,
      ground_truth_csv;
  std::string title;  // "scene0000_00, GT masks, retrieval within cad_appearances", ...
};

ScanBenchmarkReport RunScanBenchmarkJob(const ScanBenchmarkOptions& options);

}  // namespace caoa
