#include "caoa/dataset/s2c_builder.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "caoa/dataset/storage.h"
#include "caoa/geometry/sampling.h"
#include "caoa/io/json.h"
#include "caoa/sim/cad_library.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/string.h"
#include "caoa/util/timer.h"

namespace caoa {

namespace {

// Everything that changes the dataset's bytes (so not `resume`): --resume keeps a shard only
// when these match exactly.
std::string OptionsJson(const S2cBuildOptions& options) {
  const AssociationOptions& a = options.association;
  Json json;
  json["generator"] = "caoa s2c builder";
  json["scans_dir"] = options.scans_dir;
  json["annotations"] = options.annotations;
  json["cad_root"] = options.cad_root;
  json["name"] = options.name;
  json["context_radius_m"] = options.context_radius_m;
  json["target_points"] = options.target_points;
  json["seed"] = options.seed;
  json["test_fraction"] = options.test_fraction;
  json["shard"] = options.shard.ToString();
  json["use_truth_ids"] = options.use_truth_ids;
  json["only_scenes"] = options.only_scenes;
  json["min_object_points"] = options.min_object_points;
  if (!options.use_truth_ids) {
    json["association"] = {{"num_candidates", a.num_candidates},
                           {"distance_threshold_m", a.distance_threshold_m},
                           {"cad_samples", a.cad_samples},
                           {"box_margin_m", a.box_margin_m},
                           {"overlap_weight", a.overlap_weight},
                           {"box_weight", a.box_weight},
                           {"centre_weight", a.centre_weight},
                           {"accept_score", a.accept_score},
                           {"reject_score", a.reject_score},
                           {"box_only", a.box_only},
                           {"seed", a.seed}};
  }
  return json.dump();
}

Json MetricsJson(const AssociationMetrics& metrics) {
  return {{"models", metrics.models},
          {"true_positive", metrics.true_positive},
          {"false_positive", metrics.false_positive},
          {"false_negative", metrics.false_negative},
          {"true_negative", metrics.true_negative},
          {"unverified", metrics.unverified},
          {"ambiguous", metrics.ambiguous},
          {"precision", metrics.Precision()},
          {"recall", metrics.Recall()},
          {"f1", metrics.F1()},
          {"agreement", metrics.Agreement()}};
}

int CountOf(const std::map<std::string, int>& counts, const std::string& key) {
  const auto found = counts.find(key);
  return found == counts.end() ? 0 : found->second;
}

// The report of a kept shard, from its manifest (the inverse of ToJson).
void FillReport(const Json& json, S2cBuildReport* report) {
  report->scenes = json.value("scenes", 0);
  report->models = json.value("models", 0);
  report->pairs = json.value("pairs", 0);
  report->ambiguous = json.value("ambiguous", 0);
  report->truth_known = json.value("truth_known", false);
  report->skipped = json.value("skipped", std::map<std::string, int>{});
  report->pairs_per_split = json.value("pairs_per_split", std::map<std::string, int>{});
  report->scenes_per_split = json.value("scenes_per_split", std::map<std::string, int>{});
  report->flat_models = json.value("flat_models", std::vector<std::string>{});
  report->missing_scenes = json.value("missing_scenes", std::vector<std::string>{});
  report->missing_cads = json.value("missing_cads", std::set<std::string>{});
  if (json.contains("association")) {
    const Json& a = json["association"];
    report->association.models = a.value("models", 0);
    report->association.true_positive = a.value("true_positive", 0);
    report->association.false_positive = a.value("false_positive", 0);
    report->association.false_negative = a.value("false_negative", 0);
    report->association.true_negative = a.value("true_negative", 0);
    report->association.unverified = a.value("unverified", 0);
    report->association.ambiguous = a.value("ambiguous", 0);
  }
}

S2cBuildReport ReportFromJson(const std::string& text, const std::string& path) {
  const Json json = ParseJsonText(text, path);
  S2cBuildReport report;
  try {
    FillReport(json, &report);
  } catch (const Json::exception& error) {
    throw InputError(path, std::string("report: ") + error.what());
  }
  return report;
}

std::vector<ScanAnnotation> ReadAnnotationsSorted(const std::string& path) {
  std::vector<ScanAnnotation> scans =
      DirectoryExists(path) ? ReadS2cFolder(path) : ReadFullAnnotations(path);
  std::sort(scans.begin(), scans.end(),
            [](const ScanAnnotation& a, const ScanAnnotation& b) { return a.id_scan < b.id_scan; });
  for (size_t i = 1; i < scans.size(); ++i) {
    CAOA_CHECK_INPUT(scans[i].id_scan != scans[i - 1].id_scan, path,
                     "scan " << scans[i].id_scan << " is annotated twice");
  }
  return scans;
}

bool AnyInstanceId(const std::vector<ScanAnnotation>& scans) {
  for (const ScanAnnotation& scan : scans) {
    for (const AlignedModel& model : scan.aligned_models) {
      if (model.scannet_instance_id >= 0) return true;
    }
  }
  return false;
}

// The CAD meshes of a scan's models; an empty mesh where the library lacks the model or its
// file cannot be read (`unreadable` then marks it: bad CAD files skip models, not the build).
std::vector<TriangleMesh> LoadSceneCadMeshes(const ScanAnnotation& scan,
                                             const std::map<std::string, CadLibraryEntry>& library,
                                             std::vector<bool>* unreadable) {
  std::map<std::string, TriangleMesh> loaded;
  std::vector<TriangleMesh> meshes;
  unreadable->assign(scan.aligned_models.size(), false);
  for (size_t m = 0; m < scan.aligned_models.size(); ++m) {
    const std::string key = scan.aligned_models[m].Key();
    const auto entry = library.find(key);
    if (entry == library.end()) {
      meshes.emplace_back();
      continue;
    }
    auto cached = loaded.find(key);
    if (cached == loaded.end()) {
      TriangleMesh mesh;
      try {
        mesh = LoadCadModel(entry->second).mesh;
      } catch (const InputError& error) {
        LOG(WARNING) << "CAD model " << key << " skipped: " << error.what();
      }
      cached = loaded.emplace(key, std::move(mesh)).first;
    }
    (*unreadable)[m] = cached->second.empty();
    meshes.push_back(cached->second);
  }
  return meshes;
}

// Index into scene.instances.instances of each model's instance: from the annotation's ids or
// from the association. -1: no instance; -2: the id names no instance of the scan.
constexpr int kInstanceNotFound = -2;

std::vector<int> InstancesOfModels(const ScanNetScene& scene, const ScanAnnotation& scan,
                                   const std::vector<TriangleMesh>& meshes,
                                   const S2cBuildOptions& options, bool truth_known,
                                   std::vector<bool>* ambiguous, S2cBuildReport* report) {
  const size_t num_models = scan.aligned_models.size();
  std::vector<int> instances(num_models, -1);
  ambiguous->assign(num_models, false);
  if (options.use_truth_ids) {
    const auto& all = scene.instances.instances;
    for (size_t m = 0; m < num_models; ++m) {
      const int id = scan.aligned_models[m].scannet_instance_id;
      if (id < 0) continue;
      const ScanInstance* instance = scene.instances.FindByNostuffIndex(id);
      instances[m] = instance == nullptr ? kInstanceNotFound : static_cast<int>(instance - &all[0]);
    }
    return instances;
  }
  const SceneAssociation association = AssociateScene(scene, scan, meshes, options.association);
  for (size_t m = 0; m < num_models; ++m) {
    const ModelAssociation& model = association.models[m];
    instances[m] = model.instance;
    (*ambiguous)[m] = model.status == AssociationStatus::kAmbiguous;
    if (truth_known) {
      report->association.Add(model.scannet_instance_id, scan.aligned_models[m].scannet_instance_id,
                              (*ambiguous)[m]);
    }
  }
  return instances;
}

// The samples of one scan; skipped models are counted by reason.
void BuildScene(const ScanAnnotation& scan, const std::string& split,
                const std::map<std::string, CadLibraryEntry>& library,
                const S2cBuildOptions& options, bool truth_known, DatasetShardWriter* writer,
                S2cBuildReport* report) {
  const int num_models = static_cast<int>(scan.aligned_models.size());
  report->models += num_models;
  // Flat models first: they are skipped whatever else is missing, so their count does not depend
  // on which scans and CAD models are on disk.
  std::vector<bool> flat(num_models, false);
  int num_flat = 0;
  for (int m = 0; m < num_models; ++m) {
    if (!IsFlatModel(scan.aligned_models[m])) continue;
    flat[m] = true;
    ++num_flat;
    report->flat_models.push_back(scan.id_scan + " model " + std::to_string(m) + " (" +
                                  scan.aligned_models[m].Key() + ")");
  }
  if (num_flat > 0) report->skipped["flat_scale"] += num_flat;
  const std::string scene_dir = JoinPaths(options.scans_dir, scan.id_scan);
  if (!DirectoryExists(scene_dir)) {
    report->missing_scenes.push_back(scan.id_scan);
    if (num_models > num_flat) report->skipped["scene_missing"] += num_models - num_flat;
    return;
  }
  const ScanNetScene scene = ReadScanNetScene(scene_dir, scan.id_scan);
  std::vector<bool> unreadable;
  const std::vector<TriangleMesh> meshes = LoadSceneCadMeshes(scan, library, &unreadable);
  std::vector<bool> ambiguous;
  const std::vector<int> instances =
      InstancesOfModels(scene, scan, meshes, options, truth_known, &ambiguous, report);
  int scene_pairs = 0;
  for (int m = 0; m < num_models; ++m) {
    const int instance = instances[m];
    const char* skip = nullptr;
    if (flat[m]) {
      continue;  // Counted above.
    } else if (instance == -1) {
      skip = "no_instance";
    } else if (instance == kInstanceNotFound) {
      skip = "instance_not_found";
    } else if (unreadable[m]) {
      skip = "cad_unreadable";
    } else if (meshes[m].empty()) {
      skip = "cad_missing";
      report->missing_cads.insert(scan.aligned_models[m].Key());
    } else if (!(meshes[m].SurfaceArea() > 0.0)) {
      skip = "degenerate_cad";
    } else if (static_cast<int>(scene.instances.instances[instance].vertices.size()) <
               std::max(3, options.min_object_points)) {
      skip = "too_few_points";
    }
    if (skip != nullptr) {
      report->skipped[skip]++;
      continue;
    }
    CompletionSample sample = MakeS2cSample(scene, scan, m, instance, meshes[m], split, options);
    sample.association_ambiguous = ambiguous[m];
    writer->Add(sample);
    report->ambiguous += ambiguous[m];
    ++scene_pairs;
  }
  report->pairs += scene_pairs;
  report->pairs_per_split[split] += scene_pairs;
  report->scenes_per_split[split]++;
}

// One warning per kind of skipped model, counted and named (the full lists go to the manifest).
void LogSkippedModels(const S2cBuildReport& report) {
  if (!report.flat_models.empty()) {
    LOG(WARNING) << report.flat_models.size()
                 << " flat models (one scale component ~0, no training target) skipped: "
                 << JoinNamesForLog(report.flat_models, report.flat_models.size());
  }
  if (!report.missing_scenes.empty()) {
    LOG(WARNING) << report.missing_scenes.size() << " of " << report.scenes
                 << " scans have no folder in the scans folder; their models ("
                 << CountOf(report.skipped, "scene_missing")
                 << ") are skipped: " << JoinNamesForLog(report.missing_scenes);
  }
  if (!report.missing_cads.empty()) {
    const std::vector<std::string> cads(report.missing_cads.begin(), report.missing_cads.end());
    LOG(WARNING) << cads.size() << " CAD models are not in the CAD library; their annotations ("
                 << CountOf(report.skipped, "cad_missing")
                 << ") are skipped: " << JoinNamesForLog(cads, 20);
  }
  if (report.pairs == 0) {
    LOG(WARNING) << "empty dataset: no pair was written (" << report.models
                 << " annotated models, all skipped; see the reasons above)";
  }
}

}  // namespace

void S2cBuildOptions::Check() const {
  CAOA_CHECK_INPUT(DirectoryExists(scans_dir), scans_dir.empty() ? "--scans" : scans_dir,
                   "scans folder not found");
  CAOA_CHECK_INPUT(FileExists(annotations) || DirectoryExists(annotations),
                   annotations.empty() ? "--annotations" : annotations, "annotations not found");
  CAOA_CHECK_INPUT(DirectoryExists(cad_root), cad_root.empty() ? "--cad" : cad_root,
                   "CAD library folder not found");
  CAOA_CHECK_INPUT(!out_dir.empty(), "--out", "required");
  CAOA_CHECK_INPUT(context_radius_m >= 0, "context_radius_m", "must be >= 0");
  CAOA_CHECK_INPUT(target_points >= 1, "target_points", "must be >= 1");
  CAOA_CHECK_INPUT(test_fraction >= 0 && test_fraction <= 1, "test_fraction", "must be in [0, 1]");
  CAOA_CHECK_INPUT(min_object_points >= 3, "min_object_points", "must be >= 3");
  CAOA_CHECK_INPUT(shard.count >= 1 && shard.index >= 0 && shard.index < shard.count, "--shard",
                   shard.ToString() << " is not a valid shard");
  if (!use_truth_ids) association.Check();
}

std::string S2cBuildReport::ToJson() const {
  Json json;
  json["scenes"] = scenes;
  json["models"] = models;
  json["pairs"] = pairs;
  json["skipped"] = skipped;
  json["pairs_per_split"] = pairs_per_split;
  json["scenes_per_split"] = scenes_per_split;
  json["ambiguous"] = ambiguous;
  json["truth_known"] = truth_known;
  json["flat_models"] = flat_models;
  json["missing_scenes"] = missing_scenes;
  json["missing_cads"] = missing_cads;
  if (association.models > 0) json["association"] = MetricsJson(association);
  return json.dump();
}

std::string S2cBuildReport::Summary() const {
  std::ostringstream out;
  out << "S2C-Completion: " << pairs << " pairs from " << models << " annotated models in "
      << scenes << " scans" << (resumed ? " (complete shard kept, --resume)" : "") << "\n";
  for (const auto& [split, count] : pairs_per_split) {
    const auto scenes_in = scenes_per_split.find(split);
    out << "  " << split << ": " << count << " pairs, "
        << (scenes_in == scenes_per_split.end() ? 0 : scenes_in->second) << " scans\n";
  }
  for (const auto& [reason, count] : skipped)
    out << "  skipped " << reason << ": " << count << "\n";
  if (!flat_models.empty()) {
    out << "  flat models (one scale component ~0, no training target): " << flat_models.size()
        << ": " << JoinNamesForLog(flat_models, 3) << "\n";
  }
  if (!missing_scenes.empty()) {
    out << "  scans without a folder in --scans: " << missing_scenes.size() << " of " << scenes
        << ": " << JoinNamesForLog(missing_scenes, 3) << "\n";
  }
  if (!missing_cads.empty()) {
    const std::vector<std::string> cads(missing_cads.begin(), missing_cads.end());
    out << "  CAD models not in --cad: " << cads.size() << ": " << JoinNamesForLog(cads, 3)
        << (cads.size() > 3 ? " (all in the manifest's report)" : "") << "\n";
  }
  if (pairs == 0) out << "  warning: empty dataset: no pair was written\n";
  if (ambiguous > 0) out << "  ambiguous associations: " << ambiguous << "\n";
  if (association.models > 0) out << "  association vs truth: " << association.ToString() << "\n";
  if (!manifest_path.empty()) out << "  " << binary_path << "\n  " << manifest_path << "\n";
  return out.str();
}

std::string RoomOfScan(const std::string& scan_id) {
  // sceneXXXX_YY: the room is sceneXXXX.
  const size_t underscore = scan_id.rfind('_');
  if (scan_id.rfind("scene", 0) == 0 && underscore != std::string::npos && underscore > 5) {
    return scan_id.substr(0, underscore);
  }
  return scan_id;
}

std::map<std::string, std::string> SplitScansByRoom(const std::vector<ScanAnnotation>& scans,
                                                    double test_fraction, uint64_t seed) {
  const bool weigh_instances = AnyInstanceId(scans);
  std::map<std::string, double> room_weight;
  for (const ScanAnnotation& scan : scans) {
    double weight = 0;
    for (const AlignedModel& model : scan.aligned_models) {
      weight += !weigh_instances || model.scannet_instance_id >= 0;
    }
    room_weight[RoomOfScan(scan.id_scan)] += weight;
  }
  std::vector<std::pair<uint64_t, std::string>> order;
  double total = 0;
  for (const auto& [room, weight] : room_weight) {
    order.emplace_back(DeriveSeed(seed, "s2c-split:" + room), room);
    total += weight;
  }
  std::sort(order.begin(), order.end());
  // Each room goes to test when that brings the test weight closer to its target.
  const double target = test_fraction * total;
  double test_weight = 0;
  std::map<std::string, std::string> room_split;
  for (const auto& [hash, room] : order) {
    const double weight = room_weight[room];
    const bool to_test = std::abs(test_weight + weight - target) < std::abs(test_weight - target);
    room_split[room] = to_test ? "test" : "train";
    if (to_test) test_weight += weight;
  }
  std::map<std::string, std::string> scan_split;
  for (const ScanAnnotation& scan : scans) {
    scan_split[scan.id_scan] = room_split[RoomOfScan(scan.id_scan)];
  }
  return scan_split;
}

std::vector<int> ContextIndices(const Points& scan_points, const std::vector<bool>& is_object,
                                const Aabb& object_box, float context_radius_m) {
  CAOA_CHECK_EQ(scan_points.size(), is_object.size());
  const Aabb context_box = object_box.GrownBy(context_radius_m);
  std::vector<int> context;
  for (size_t v = 0; v < scan_points.size(); ++v) {
    if (!is_object[v] && context_box.Contains(scan_points[v])) {
      context.push_back(static_cast<int>(v));
    }
  }
  return context;
}

CompletionSample MakeS2cSample(const ScanNetScene& scene, const ScanAnnotation& annotation,
                               int model_index, int instance_index, const TriangleMesh& cad_mesh,
                               const std::string& split, const S2cBuildOptions& options) {
  const AlignedModel& model = annotation.aligned_models.at(model_index);
  const ScanInstance& instance = scene.instances.instances.at(instance_index);
  CAOA_CHECK_GE(instance.vertices.size(), 3u)
      << annotation.id_scan << " instance " << instance.nostuff_index << " has too few points";
  CompletionSample sample;
  sample.kind = DatasetKind::kS2cCompletion;
  sample.sample_id = annotation.id_scan + "/" + std::to_string(model_index);
  sample.scene_id = annotation.id_scan;
  sample.catid_cad = model.catid_cad;
  sample.id_cad = model.id_cad;
  sample.symmetry = model.sym;
  sample.split = split;
  sample.cad_bbox = model.bbox;
  sample.cad_center = model.center;
  sample.scannet_instance_id = instance.nostuff_index;

  const Points& vertices = scene.mesh.vertices;
  std::vector<bool> is_object(vertices.size(), false);
  for (int v : instance.vertices) {
    sample.object.push_back(vertices.at(v));
    is_object[v] = true;
  }
  for (int v : ContextIndices(vertices, is_object, Aabb::FromPoints(sample.object),
                              options.context_radius_m)) {
    sample.context.push_back(vertices[v]);
  }

  // The full matrix product (not the decomposed Pose9) poses the target, so that no shear of a
  // non-uniformly scaled model is lost.
  const Eigen::Matrix4d scan_from_cad =
      annotation.world_from_scan.InverseMatrix() * model.world_from_cad.Matrix();
  sample.scan_from_cad = Pose9::FromMatrix(scan_from_cad);
  TriangleMesh posed = cad_mesh;
  TransformMesh(scan_from_cad, &posed);
  CAOA_CHECK(posed.SurfaceArea() > 0.0) << model.Key() << ": CAD mesh without area";
  Rng rng(DeriveSeed(options.seed, "s2c-target:" + sample.sample_id));
  sample.target = SampleSurfaceUniform(posed, options.target_points, &rng);
  return sample;
}

S2cBuildReport BuildS2cDataset(const S2cBuildOptions& options) {
  options.Check();
  Timer timer;
  S2cBuildReport report;
  report.binary_path = ShardBinaryPath(options.out_dir, options.name, options.shard);
  report.manifest_path = ShardManifestPath(options.out_dir, options.name, options.shard);
  const std::string options_json = OptionsJson(options);
  if (options.resume && IsCompleteShard(report.manifest_path, options_json)) {
    const DatasetReader kept = DatasetReader::OpenShard(report.manifest_path);
    S2cBuildReport kept_report =
        ReportFromJson(kept.shards().front().report_json, report.manifest_path);
    kept_report.resumed = true;
    kept_report.binary_path = report.binary_path;
    kept_report.manifest_path = report.manifest_path;
    kept_report.seconds = timer.ElapsedSeconds();
    LOG(INFO) << report.manifest_path << ": complete shard with the same options, kept";
    return kept_report;
  }

  const std::vector<ScanAnnotation> all_scans = ReadAnnotationsSorted(options.annotations);
  report.truth_known = AnyInstanceId(all_scans);
  CAOA_CHECK_INPUT(options.use_truth_ids ? report.truth_known : true, options.annotations,
                   "no model carries a scannet_instance_id (a Scan2CAD full_annotations.json?): "
                   "build with the association instead of the annotated ids");
  const std::map<std::string, std::string> splits =
      SplitScansByRoom(all_scans, options.test_fraction, options.seed);
  std::vector<const ScanAnnotation*> scans;
  for (const ScanAnnotation& scan : all_scans) {
    const auto& only = options.only_scenes;
    if (only.empty() || std::find(only.begin(), only.end(), scan.id_scan) != only.end()) {
      scans.push_back(&scan);
    }
  }
  CAOA_CHECK_INPUT(!scans.empty(), options.annotations, "no scans to build");

  std::map<std::string, CadLibraryEntry> library;
  for (CadLibraryEntry& entry : ListCadLibrary(options.cad_root)) {
    library.emplace(entry.Key(), std::move(entry));
  }
  ShardWriterOptions writer_options;
  writer_options.dir = options.out_dir;
  writer_options.name = options.name;
  writer_options.shard = options.shard;
  writer_options.kind = DatasetKind::kS2cCompletion;
  writer_options.seed = options.seed;
  writer_options.options_json = options_json;
  DatasetShardWriter writer(writer_options);

  std::vector<const ScanAnnotation*> mine;
  for (size_t k = 0; k < scans.size(); ++k) {
    if (options.shard.Owns(k)) mine.push_back(scans[k]);
  }
  Progress progress("s2c dataset " + options.shard.ToString(), mine.size());
  for (const ScanAnnotation* scan : mine) {
    BuildScene(*scan, splits.at(scan->id_scan), library, options, report.truth_known, &writer,
               &report);
    ++report.scenes;
    progress.Advance(1, scan->id_scan + ", " + std::to_string(report.pairs) + " pairs");
  }
  progress.Finish(std::to_string(report.pairs) + " pairs");
  LogSkippedModels(report);
  writer.Commit(report.ToJson());
  report.seconds = timer.ElapsedSeconds();
  return report;
}

}  // namespace caoa
