#include "caoa/pipeline/scan_benchmark.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include "caoa/dataset/association.h"
#include "caoa/io/categories.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/outputs.h"
#include "caoa/pipeline/segmenter_masks.h"
#include "caoa/render/image.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/string.h"

namespace caoa {

namespace {

// Predictions farther than this from an annotated model without an instance are not tied to it.
constexpr double kNearestReachM = 1.0;
// A mask overlapping an instance less is not that object's mask (a bit of it leaked over).
constexpr double kMinMaskIou = 0.1;

double VertexIou(const std::vector<int>& a_sorted, const std::vector<int>& b_sorted) {
  if (a_sorted.empty() || b_sorted.empty()) return 0.0;
  size_t i = 0, j = 0, both = 0;
  while (i < a_sorted.size() && j < b_sorted.size()) {
    if (a_sorted[i] < b_sorted[j]) {
      ++i;
    } else if (b_sorted[j] < a_sorted[i]) {
      ++j;
    } else {
      ++both, ++i, ++j;
    }
  }
  return static_cast<double>(both) / static_cast<double>(a_sorted.size() + b_sorted.size() - both);
}

std::vector<int> Sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

std::string ShortKey(const std::string& key) {  // "03001627_3289bcc9..." -> "03001627_3289bcc9"
  return key.size() > 17 ? key.substr(0, 17) : key;
}

// The annotation of `scan_id` in a per-scene S2C file, a folder of them or a full_annotations.json
// (a JSON array).
ScanAnnotation ReadScanAnnotation(const std::string& path, const std::string& scan_id) {
  if (!DirectoryExists(path)) {
    std::ifstream in(path);
    char first = 0;
    while (in.get(first) && std::isspace(static_cast<unsigned char>(first))) {
    }
    if (first != '[') return ReadS2cScene(path);
  }
  const std::vector<ScanAnnotation> scans =
      DirectoryExists(path) ? ReadS2cFolder(path) : ReadFullAnnotations(path);
  for (const ScanAnnotation& scan : scans) {
    if (scan.id_scan == scan_id) return scan;
  }
  throw InputError(path, "no annotation of scan " + scan_id);
}

}  // namespace

const char* TruthInstanceRuleName(TruthInstanceRule rule) {
  switch (rule) {
    case TruthInstanceRule::kInstanceId:
      return "id";
    case TruthInstanceRule::kAssociation:
      return "association";
    case TruthInstanceRule::kNone:
      break;
  }
  return "none";
}

const char* PredictionRuleName(PredictionRule rule) {
  switch (rule) {
    case PredictionRule::kBenchmark:
      return "benchmark";
    case PredictionRule::kMask:
      return "mask";
    case PredictionRule::kNearest:
      return "nearest";
    case PredictionRule::kNone:
      break;
  }
  return "none";
}

int ScanBenchmarkScore::Aligned() const { return benchmark.Aligned(); }

TruthInstances FindTruthInstances(const ScanNetScene& scene, const ScanAnnotation& annotation,
                                  CadPool& library) {
  const size_t num_models = annotation.aligned_models.size();
  TruthInstances truth;
  std::vector<int>& instance_of_model = truth.instance_of_model;
  std::vector<TruthInstanceRule>& instance_rule = truth.rule;
  std::vector<bool>& ambiguous = truth.ambiguous;
  instance_of_model.assign(num_models, -1);
  instance_rule.assign(num_models, TruthInstanceRule::kNone);
  ambiguous.assign(num_models, false);
  std::set<int> taken_instances;
  bool any_without_id = false;
  for (size_t m = 0; m < num_models; ++m) {
    const ScanInstance* instance =
        scene.instances.FindByNostuffIndex(annotation.aligned_models[m].scannet_instance_id);
    if (instance == nullptr) {
      any_without_id = true;
      continue;
    }
    instance_of_model[m] = static_cast<int>(instance - scene.instances.instances.data());
    instance_rule[m] = TruthInstanceRule::kInstanceId;
    taken_instances.insert(instance_of_model[m]);
  }
  if (any_without_id && !scene.instances.instances.empty()) {
    std::vector<TriangleMesh> meshes(num_models);
    for (size_t m = 0; m < num_models; ++m) {
      const std::string key = annotation.aligned_models[m].Key();
      if (!library.Contains(key)) continue;
      if (const CadModel* model = library.Model(key)) meshes[m] = model->mesh;
    }
    const SceneAssociation association =
        AssociateScene(scene, annotation, meshes, AssociationOptions());
    for (size_t m = 0; m < num_models; ++m) {
      const ModelAssociation& found = association.models[m];
      if (instance_rule[m] != TruthInstanceRule::kNone || found.instance < 0 ||
          found.status == AssociationStatus::kUnmatched || taken_instances.count(found.instance)) {
        continue;
      }
      instance_of_model[m] = found.instance;
      instance_rule[m] = TruthInstanceRule::kAssociation;
      ambiguous[m] = found.status == AssociationStatus::kAmbiguous;
      taken_instances.insert(found.instance);
    }
  }

  return truth;
}

ScanBenchmarkScore ScoreScanBenchmark(const ScanNetScene& scene, const ScanAnnotation& annotation,
                                      const CadAppearances& appearances,
                                      const std::vector<PredictionRow>& rows,
                                      const SceneAlignment& alignment, const ScanObjects& objects,
                                      CadPool& library, const BenchmarkOptions& options) {
  ScanBenchmarkScore score;
  score.scan_id = annotation.id_scan;
  score.benchmark =
      EvaluateBenchmark({annotation}, appearances, {{annotation.id_scan, rows}}, options);
  std::vector<const PredictionRow*> data;  // Rows as the benchmark numbers them.
  for (const PredictionRow& row : rows) {
    if (!row.header) data.push_back(&row);
  }
  CAOA_CHECK_INPUT(
      data.size() == alignment.objects.size(),
      rows.empty() ? annotation.id_scan : rows.front().path,
      data.size() << " prediction rows for " << alignment.objects.size() << " aligned objects");

  // Which rows the benchmark scores at all (within the scan's counts, in file order).
  std::vector<bool> scored(data.size(), false);
  {
    const auto it = appearances.find(annotation.id_scan);
    std::map<std::string, int> used;
    for (size_t r = 0; r < data.size(); ++r) {
      const std::string key = data[r]->catid_cad + "_" + data[r]->id_cad;
      const int allowed =
          it == appearances.end() || !it->second.count(key) ? 0 : it->second.at(key);
      if (used[key] < allowed) {
        ++used[key];
        scored[r] = true;
      }
    }
  }
  std::map<std::string, Symmetry> symmetry_of_cad;  // As the benchmark: the annotated labels.
  for (const AlignedModel& model : annotation.aligned_models)
    symmetry_of_cad[model.Key()] = model.sym;

  // The mask of each row.
  std::map<int, const ScanObject*> object_of_instance;
  for (const ScanObject& object : objects.objects) object_of_instance[object.instance_id] = &object;
  std::vector<std::vector<int>> row_vertices(data.size());
  for (size_t r = 0; r < data.size(); ++r) {
    const auto it = object_of_instance.find(alignment.objects[r].instance_id);
    if (it != object_of_instance.end()) row_vertices[r] = Sorted(it->second->vertices);
  }

  // Each annotated model's instance: its id, else the association.
  const TruthInstances truth = FindTruthInstances(scene, annotation, library);
  const size_t num_models = annotation.aligned_models.size();
  const std::vector<int>& instance_of_model = truth.instance_of_model;
  const std::vector<TruthInstanceRule>& instance_rule = truth.rule;
  const std::vector<bool>& ambiguous = truth.ambiguous;

  const std::vector<PredictionRow> truth_rows = GroundTruthAsPredictions(annotation);
  std::vector<int> row_owner(data.size(), -1);
  score.objects.resize(num_models);
  for (size_t m = 0; m < num_models; ++m) {
    const AlignedModel& model = annotation.aligned_models[m];
    ScanObjectScore& object = score.objects[m];
    object.model_index = static_cast<int>(m);
    object.category = BenchmarkClassName(BenchmarkClassOfSynset(model.catid_cad));
    object.annotated_model = model.Key();
    object.symmetry = model.sym;
    object.instance_rule = instance_rule[m];
    object.association_ambiguous = ambiguous[m];
    if (instance_of_model[m] >= 0) {
      const ScanInstance& instance = scene.instances.instances[instance_of_model[m]];
      object.instance_object_id = instance.object_id;
      object.instance_label = instance.label;
    }
    for (const GroundTruthOutcome& outcome : score.benchmark.outcomes) {
      if (outcome.model_index != object.model_index || !outcome.aligned) continue;
      object.aligned = true;
      object.prediction_rule = PredictionRule::kBenchmark;
      object.prediction_row = outcome.prediction_index;
      row_owner[outcome.prediction_index] = object.model_index;
    }
  }
  // Models the benchmark left: the free row with the best mask overlap with their instance.
  for (ScanObjectScore& object : score.objects) {
    const int instance = instance_of_model[object.model_index];
    if (object.prediction_row >= 0 || instance < 0) continue;
    const std::vector<int> truth = Sorted(scene.instances.instances[instance].vertices);
    double best = kMinMaskIou;
    for (size_t r = 0; r < data.size(); ++r) {
      if (row_owner[r] >= 0) continue;
      const double iou = VertexIou(row_vertices[r], truth);
      if (iou >= best) {
        best = iou;
        object.prediction_row = static_cast<int>(r);
      }
    }
    if (object.prediction_row >= 0) {
      object.prediction_rule = PredictionRule::kMask;
      row_owner[object.prediction_row] = object.model_index;
    }
  }
  // Models without an instance: the nearest free row of the same class.
  for (ScanObjectScore& object : score.objects) {
    if (object.prediction_row >= 0 || instance_of_model[object.model_index] >= 0) continue;
    const Pose9& truth = truth_rows[object.model_index].pose;
    double best = kNearestReachM;
    for (size_t r = 0; r < data.size(); ++r) {
      if (row_owner[r] >= 0 ||
          BenchmarkClassName(BenchmarkClassOfSynset(data[r]->catid_cad)) != object.category) {
        continue;
      }
      const double distance = (data[r]->pose.translation - truth.translation).norm();
      if (distance <= best) {
        best = distance;
        object.prediction_row = static_cast<int>(r);
      }
    }
    if (object.prediction_row >= 0) {
      object.prediction_rule = PredictionRule::kNearest;
      row_owner[object.prediction_row] = object.model_index;
    }
  }
  // The errors of each tied row against its model, as the benchmark computes them.
  for (ScanObjectScore& object : score.objects) {
    const int instance = instance_of_model[object.model_index];
    if (object.prediction_row < 0) continue;
    const PredictionRow& row = *data[object.prediction_row];
    const Pose9& truth = truth_rows[object.model_index].pose;
    object.retrieved_model = row.catid_cad + "_" + row.id_cad;
    object.same_model = object.retrieved_model == object.annotated_model;
    object.scored = scored[object.prediction_row];
    object.mask_instance_id = alignment.objects[object.prediction_row].instance_id;
    if (instance >= 0) {
      object.mask_iou = VertexIou(row_vertices[object.prediction_row],
                                  Sorted(scene.instances.instances[instance].vertices));
    }
    const auto sym = symmetry_of_cad.find(object.retrieved_model);
    object.errors = ComputeAlignmentErrors(
        row.pose, truth, sym != symmetry_of_cad.end() ? sym->second : object.symmetry);
    object.scale_ratio = row.pose.scale.cwiseQuotient(truth.scale);
    object.translation_ok = object.errors.translation_m <= options.max_translation_m;
    object.rotation_ok = object.errors.rotation_deg <= options.max_rotation_deg;
    object.scale_ok = object.errors.scale_percent <= options.max_scale_percent;
  }
  for (size_t r = 0; r < data.size(); ++r) {
    if (row_owner[r] < 0) score.unattributed_rows.push_back(static_cast<int>(r));
  }
  return score;
}

std::string ScanBenchmarkMarkdown(const ScanBenchmarkScore& score, const std::string& title,
                                  const BenchmarkOptions& options) {
  std::string out = "# " + title + "\n\n";
  out += StrCat("Scan2CAD benchmark (translation <= ", options.max_translation_m * 100,
                " cm, rotation <= ", options.max_rotation_deg,
                " deg modulo symmetry, scale <= ", options.max_scale_percent, "%): **",
                score.benchmark.Aligned(), " of ", score.benchmark.Total(),
                "** annotated objects aligned (", score.benchmark.num_predictions, " predictions, ",
                score.benchmark.num_predictions_skipped, " skipped by the scan's counts).\n\n");
  out += FormatBenchmarkTable({{"this scan", score.benchmark}}, TableLayout::kNineClasses);
  out +=
      "\nPer annotated object (errors of the prediction tied to it, in **bold** where over the "
      "threshold; `prediction` says how it was tied: the benchmark's match, the mask overlapping "
      "the object's instance most, or the nearest of the same class; `mask` is the mask the "
      "prediction came from, with its vertex IoU with the object's instance):\n\n"
      "| # | class | annotated | sym | instance | prediction | retrieved | t (m) | rot (deg) | "
      "scale (%) | scale ratio x/y/z | mask (IoU) | pass |\n"
      "|---:|---|---|---|---|---|---|---:|---:|---:|---|---|---|\n";
  char line[512];
  for (const ScanObjectScore& o : score.objects) {
    const std::string instance = o.instance_object_id >= 0
                                     ? StrCat(o.instance_object_id, " ", o.instance_label, " (",
                                              TruthInstanceRuleName(o.instance_rule),
                                              o.association_ambiguous ? ", ambiguous" : "", ")")
                                     : "-";
    if (o.prediction_row < 0) {
      std::snprintf(line, sizeof(line),
                    "| %d | %s | %s | %s | %s | - | - | - | - | - | - | - | no |\n", o.model_index,
                    o.category.c_str(), ShortKey(o.annotated_model).c_str(),
                    SymmetryLabel(o.symmetry) + 6, instance.c_str());
      out += line;
      continue;
    }
    const auto bold = [](bool ok, const std::string& text) {
      return ok ? text : "**" + text + "**";
    };
    char t[32], r[32], s[32], ratio[64];
    std::snprintf(t, sizeof(t), "%.3f", o.errors.translation_m);
    std::snprintf(r, sizeof(r), "%.1f", o.errors.rotation_deg);
    std::snprintf(s, sizeof(s), "%.1f", o.errors.scale_percent);
    std::snprintf(ratio, sizeof(ratio), "%.2f %.2f %.2f", o.scale_ratio.x(), o.scale_ratio.y(),
                  o.scale_ratio.z());
    const std::string retrieved = ShortKey(o.retrieved_model) + (o.same_model ? " (same)" : "") +
                                  (o.scored ? "" : " (not counted)");
    const std::string mask = o.mask_instance_id >= 0 ? StrCat(o.mask_instance_id, " (",
                                                              std::lround(100 * o.mask_iou), "%)")
                                                     : "-";
    std::snprintf(line, sizeof(line),
                  "| %d | %s | %s | %s | %s | row %d (%s) | %s | %s | %s | %s | %s | %s | %s |\n",
                  o.model_index, o.category.c_str(), ShortKey(o.annotated_model).c_str(),
                  SymmetryLabel(o.symmetry) + 6, instance.c_str(), o.prediction_row,
                  PredictionRuleName(o.prediction_rule), retrieved.c_str(),
                  bold(o.translation_ok, t).c_str(), bold(o.rotation_ok, r).c_str(),
                  bold(o.scale_ok, s).c_str(), ratio, mask.c_str(), o.aligned ? "yes" : "no");
    out += line;
  }
  int uncounted_passes = 0;  // Poses within all three thresholds the benchmark does not count.
  for (const ScanObjectScore& o : score.objects) {
    uncounted_passes += o.PoseWithinThresholds() && !o.aligned;
  }
  if (uncounted_passes > 0) {
    out += StrCat("\n", uncounted_passes,
                  " more objects have a prediction of their class within all three thresholds "
                  "that the benchmark does not count (its model is beyond the scan's counts, or "
                  "the row was used up by another object).\n");
  }
  out += StrCat("\n", score.unattributed_rows.size(),
                " prediction rows are tied to no annotated object");
  if (!score.unattributed_rows.empty()) {
    out += ":";
    for (int r : score.unattributed_rows) out += StrCat(" ", r);
  }
  out += ".\n";
  return out;
}

Json ScanBenchmarkJson(const ScanBenchmarkScore& score, const BenchmarkOptions& options) {
  Json objects = Json::array();
  for (const ScanObjectScore& o : score.objects) {
    Json row = {{"model_index", o.model_index},
                {"category", o.category},
                {"annotated_model", o.annotated_model},
                {"symmetry", SymmetryLabel(o.symmetry)},
                {"instance_rule", TruthInstanceRuleName(o.instance_rule)},
                {"association_ambiguous", o.association_ambiguous},
                {"instance_object_id", o.instance_object_id},
                {"instance_label", o.instance_label},
                {"aligned", o.aligned},
                {"prediction_rule", PredictionRuleName(o.prediction_rule)},
                {"prediction_row", o.prediction_row}};
    if (o.prediction_row >= 0) {
      row["retrieved_model"] = o.retrieved_model;
      row["same_model"] = o.same_model;
      row["counted"] = o.scored;
      row["mask_instance_id"] = o.mask_instance_id;
      row["mask_iou"] = o.mask_iou;
      row["translation_m"] = o.errors.translation_m;
      row["rotation_deg"] = o.errors.rotation_deg;
      row["scale_percent"] = o.errors.scale_percent;
      row["scale_ratio"] = {o.scale_ratio.x(), o.scale_ratio.y(), o.scale_ratio.z()};
      row["translation_ok"] = o.translation_ok;
      row["rotation_ok"] = o.rotation_ok;
      row["scale_ok"] = o.scale_ok;
      row["pose_within_thresholds"] = o.PoseWithinThresholds();
    }
    objects.push_back(row);
  }
  return {
      {"scan_id", score.scan_id},
      {"aligned", score.benchmark.Aligned()},
      {"total", score.benchmark.Total()},
      {"benchmark", ParseJsonText(BenchmarkResultToJson(score.benchmark, options), "benchmark")},
      {"objects", objects},
      {"unattributed_rows", score.unattributed_rows}};
}

ScanBenchmarkMasks ParseScanBenchmarkMasks(const std::string& name) {
  if (name == "gt") return ScanBenchmarkMasks::kGroundTruth;
  if (name == "segmenter") return ScanBenchmarkMasks::kSegmenter;
  throw InputError("--masks", "'" + name + "' is not gt or segmenter");
}

void ScanBenchmarkOptions::Check() const {
  CAOA_CHECK_INPUT(!scan.empty(), "--scan", "required");
  CAOA_CHECK_INPUT(DirectoryExists(scan), scan, "scan folder not found");
  CAOA_CHECK_INPUT(!annotation.empty(), "--annotation", "required");
  CAOA_CHECK_INPUT(FileExists(annotation) || DirectoryExists(annotation), annotation,
                   "annotation not found");
  CAOA_CHECK_INPUT(!library.empty(), "--library", "required");
  CAOA_CHECK_INPUT(DirectoryExists(library), library, "CAD library folder not found");
  CAOA_CHECK_INPUT(
      cad_appearances.empty() || FileExists(cad_appearances) || DirectoryExists(cad_appearances),
      cad_appearances, "cad_appearances not found");
  CAOA_CHECK_INPUT(masks != ScanBenchmarkMasks::kSegmenter || FileExists(segmenter),
                   segmenter.empty() ? "--segmenter" : segmenter, "segmenter model not found");
  CAOA_CHECK_INPUT(!out_dir.empty(), "--out", "required");
  aligner.Check();
  benchmark.Check();
}

ScanBenchmarkReport RunScanBenchmarkJob(const ScanBenchmarkOptions& options) {
  options.Check();
  const ScanNetScene scene = ReadScanInput(options.scan);
  const ScanAnnotation annotation = ReadScanAnnotation(options.annotation, scene.scene_id);
  CAOA_CHECK_INPUT(annotation.id_scan == scene.scene_id, options.annotation,
                   "annotates scan " << annotation.id_scan << ", not " << scene.scene_id);
  CAOA_CHECK_INPUT(!annotation.aligned_models.empty(), options.annotation,
                   "no annotated models in scan " << scene.scene_id);
  CAOA_CHECK_INPUT(!scene.instances.instances.empty(), options.scan,
                   "the scan has no aggregation: a benchmark scan needs its ground-truth "
                   "instances (for --masks gt, and to tie masks to annotated objects)");

  ScanObjects objects;
  std::string mask_name;
  if (options.masks == ScanBenchmarkMasks::kGroundTruth) {
    objects = ObjectsFromAggregation(scene.instances);
    mask_name = "GT masks";
  } else {
    objects = LoadSegmenterMasks(options.segmenter, options.runner_up_ratio)(scene);
    mask_name = "segmenter masks (" + Basename(options.segmenter) + ")";
  }
  std::vector<std::string> candidates;
  if (!options.cad_appearances.empty()) {
    const CadAppearances restriction = ReadCandidateAppearances(options.cad_appearances);
    candidates = CandidateModels(&restriction, scene.scene_id);
    CAOA_CHECK_INPUT(!candidates.empty(), options.cad_appearances,
                     "has no models of scan " << scene.scene_id);
  }

  ScanBenchmarkReport report;
  report.title = scene.scene_id + ", " + mask_name + ", " +
                 (candidates.empty() ? "open retrieval" : "retrieval within cad_appearances");
  if (options.aligner.method != AlignMethod::kCaoa) {
    report.title += StrCat(", ", AlignMethodName(options.aligner.method));
  }
  CreateDirectories(options.out_dir);
  AlignerOptions aligner_options = options.aligner;
  if (aligner_options.cache_dir.empty()) {
    aligner_options.cache_dir = JoinPaths(options.out_dir, "cache");
  }
  SceneAligner aligner(options.library, options.models_dir, aligner_options);
  LOG(INFO) << report.title << ": aligning " << objects.objects.size() << " masks with "
            << (candidates.empty() ? "every library model of their categories"
                                   : StrCat(candidates.size(), " counted candidate models"));
  const SceneAlignment alignment =
      aligner.Align(scene.scene_id, scene.mesh.vertices, objects, candidates);
  aligner.SaveCaches();
  SceneOutputOptions outputs;
  outputs.settings = Json{{"masks", mask_name},
                          {"retrieval", candidates.empty() ? "open" : "cad_appearances"},
                          {"library", options.library},
                          {"models", options.models_dir}};
  const SceneOutputPaths paths =
      WriteSceneAlignment(JoinPaths(options.out_dir, "align"), alignment, scene.mesh,
                          aligner.library(), AlignMethodName(aligner_options.method), outputs);
  report.predictions_csv = paths.csv;
  report.render_path = paths.render;

  // The ground truth as benchmark predictions (as `caoa gt-to-csv`), scored as a self-check.
  const CadAppearances appearances = AppearancesFromAnnotations({annotation});
  report.ground_truth_csv = JoinPaths(options.out_dir, "ground_truth/" + scene.scene_id + ".csv");
  CreateDirectories(Dirname(report.ground_truth_csv));
  WritePredictionCsv(report.ground_truth_csv, GroundTruthAsPredictions(annotation));
  report.ground_truth_aligned =
      EvaluateBenchmark({annotation}, appearances,
                        {{scene.scene_id, ReadPredictionRows(report.ground_truth_csv)}},
                        options.benchmark)
          .Aligned();

  report.score =
      ScoreScanBenchmark(scene, annotation, appearances, ReadPredictionRows(report.predictions_csv),
                         alignment, objects, aligner.library(), options.benchmark);

  // The annotated models posed over the scan, for comparison with the alignment's render.
  SceneAlignment truth;
  truth.scan_id = scene.scene_id;
  std::vector<std::string> not_rendered;
  for (size_t m = 0; m < annotation.aligned_models.size(); ++m) {
    const AlignedModel& model = annotation.aligned_models[m];
    if (IsFlatModel(model) || !aligner.library().Contains(model.Key()) ||
        aligner.library().Model(model.Key()) == nullptr) {
      not_rendered.push_back(StrCat(m));
      continue;
    }
    ObjectAlignment object;
    object.instance_id = report.score.objects[m].instance_object_id;
    object.label = report.score.objects[m].category;
    object.catid_cad = model.catid_cad;
    object.id_cad = model.id_cad;
    object.symmetry = model.sym;
    object.scan_from_cad = Pose9::FromMatrix(annotation.world_from_scan.InverseMatrix() *
                                             model.world_from_cad.Matrix());
    object.cad_center = model.center;
    truth.objects.push_back(object);
  }
  report.ground_truth_render_path = JoinPaths(options.out_dir, "ground_truth_render.png");
  WritePng(report.ground_truth_render_path,
           RenderSceneAlignment(truth, scene.mesh, aligner.library()));

  std::string markdown = ScanBenchmarkMarkdown(report.score, report.title, options.benchmark);
  markdown += StrCat("\nGround truth written as benchmark predictions (`", report.ground_truth_csv,
                     "`) scores ", report.ground_truth_aligned, " of ",
                     annotation.aligned_models.size(), ".\n");
  markdown += "\nRender of the alignment: `" + report.render_path + "`; the annotated models: `" +
              report.ground_truth_render_path + "`" +
              (not_rendered.empty() ? ""
                                    : " (not in the library or flat, not drawn: " +
                                          JoinNamesForLog(not_rendered, 40) + ")") +
              ".\n";
  report.table_path = JoinPaths(options.out_dir, "objects.md");
  WriteFileAtomic(report.table_path, markdown);
  Json json = ScanBenchmarkJson(report.score, options.benchmark);
  json["title"] = report.title;
  json["masks"] = options.masks == ScanBenchmarkMasks::kGroundTruth ? "gt" : "segmenter";
  json["retrieval"] = candidates.empty() ? "open" : "cad_appearances";
  json["library"] = options.library;
  json["models"] = options.models_dir;
  json["ground_truth_aligned"] = report.ground_truth_aligned;
  json["predictions_csv"] = report.predictions_csv;
  json["ground_truth_csv"] = report.ground_truth_csv;
  json["render"] = report.render_path;
  json["ground_truth_render"] = report.ground_truth_render_path;
  json["alignment_seconds"] = alignment.seconds.total;
  report.json_path = JoinPaths(options.out_dir, "objects.json");
  WriteJsonFile(report.json_path, json);
  WriteFileAtomic(JoinPaths(options.out_dir, "benchmark.json"),
                  BenchmarkResultToJson(report.score.benchmark, options.benchmark));
  return report;
}

}  // namespace caoa
