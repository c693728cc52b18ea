#include "caoa/pipeline/viewer_page.h"

#include <nettle/base64.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <optional>

#include "caoa/io/categories.h"
#include "caoa/io/json.h"
#include "caoa/io/ply.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/scan_objects.h"
#include "caoa/pipeline/viewer_script.h"
#include "caoa/render/color.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {

void ViewJobOptions::Check() const {
  CAOA_CHECK_INPUT(!result_dir.empty(), "--result", "required");
  CAOA_CHECK_INPUT(DirectoryExists(JoinPaths(result_dir, "scans")), result_dir,
                   "not a `caoa align` output folder (no scans/ folder)");
  if (!library.empty()) {
    CAOA_CHECK_INPUT(DirectoryExists(library), library, "library folder not found");
  }
  if (!annotation.empty()) {
    CAOA_CHECK_INPUT(FileExists(annotation) || DirectoryExists(annotation), annotation,
                     "annotation not found");
  }
  for (const std::string& scan : scans) {
    CAOA_CHECK_INPUT(FileExists(scan) || DirectoryExists(scan), scan, "scan not found");
  }
  CAOA_CHECK_INPUT(max_scan_faces >= 1000, "--max-scan-faces",
                   "must be at least 1000, got " << max_scan_faces);
  thresholds.Check();
}

namespace {

// ---- encoding --------------------------------------------------------------------------------

static_assert(sizeof(float) == 4, "float32 arrays");

std::string Base64(const void* data, size_t bytes) {
  std::string out(BASE64_ENCODE_RAW_LENGTH(bytes), '\0');
  base64_encode_raw(out.data(), bytes, static_cast<const uint8_t*>(data));
  return out;
}

// Little-endian float32 xyz (this library runs on little-endian machines only: x86-64, arm64).
std::string EncodePoints(const Points& points) {
  std::vector<float> flat;
  flat.reserve(points.size() * 3);
  for (const Vector3f& p : points) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
  return Base64(flat.data(), flat.size() * sizeof(float));
}

std::string EncodeFaces(const std::vector<Vector3i>& faces) {
  std::vector<uint32_t> flat;
  flat.reserve(faces.size() * 3);
  for (const Vector3i& f : faces) {
    for (int k = 0; k < 3; ++k) flat.push_back(static_cast<uint32_t>(f[k]));
  }
  return Base64(flat.data(), flat.size() * sizeof(uint32_t));
}

std::string EncodeColors(const Points& colors) {
  std::vector<uint8_t> flat;
  flat.reserve(colors.size() * 3);
  for (const Vector3f& c : colors) {
    for (int k = 0; k < 3; ++k) {
      flat.push_back(static_cast<uint8_t>(std::lround(255.0f * std::clamp(c[k], 0.0f, 1.0f))));
    }
  }
  return Base64(flat.data(), flat.size());
}

Json MeshJson(const TriangleMesh& mesh, bool with_colors) {
  Json json = {{"vertices", EncodePoints(mesh.vertices)},
               {"faces", mesh.faces.empty() ? Json() : Json(EncodeFaces(mesh.faces))}};
  if (with_colors && mesh.vertex_colors.size() == mesh.vertices.size() && !mesh.vertices.empty()) {
    json["colors"] = EncodeColors(mesh.vertex_colors);
  }
  return json;
}

// The 8 corners of the box `center` +- `half` of a frame, mapped by `matrix` (x fastest).
Points BoxCorners(const Eigen::Matrix4d& matrix, const Eigen::Vector3d& center,
                  const Eigen::Vector3d& half) {
  Points corners;
  for (int z = 0; z < 2; ++z) {
    for (int y = 0; y < 2; ++y) {
      for (int x = 0; x < 2; ++x) {
        const Eigen::Vector3d p =
            center + Eigen::Vector3d(x ? half.x() : -half.x(), y ? half.y() : -half.y(),
                                     z ? half.z() : -half.z());
        corners.push_back((matrix * p.homogeneous()).head<3>().cast<float>());
      }
    }
  }
  return corners;
}

Json CornersJson(const Points& corners) {
  Json json = Json::array();
  for (const Vector3f& c : corners) json.insert(json.end(), {c.x(), c.y(), c.z()});
  return json;
}

Json AabbCorners(const Aabb& box) {
  return CornersJson(BoxCorners(Eigen::Matrix4d::Identity(), box.Center().cast<double>(),
                                (0.5f * box.Extent()).cast<double>()));
}

// A 4x4 matrix as three.js's Matrix4.fromArray takes it: column-major.
Json MatrixJson(const Eigen::Matrix4d& matrix) {
  Json json = Json::array();
  for (int column = 0; column < 4; ++column) {
    for (int row = 0; row < 4; ++row) json.push_back(matrix(row, column));
  }
  return json;
}

// The page's models: each mesh once, in its CAD frame, for the objects and annotated models that
// show it (with their own matrices).
class PageModels {
 public:
  explicit PageModels(CadPool* library) : library_(library) {}
  // Whether the library has the model; adds its mesh to the page the first time.
  bool Use(const std::string& key) {
    if (models_.contains(key)) return true;
    const CadModel* model = library_->Contains(key) ? library_->Model(key) : nullptr;
    if (model == nullptr) return false;
    models_[key] = MeshJson(model->mesh, /*with_colors=*/false);
    return true;
  }
  const CadModel* Model(const std::string& key) {
    return library_->Contains(key) ? library_->Model(key) : nullptr;
  }
  Json& json() { return models_; }

 private:
  CadPool* library_;
  Json models_ = Json::object();
};

// ---- alignment.json ----------------------------------------------------------------------------

Pose9 ReadPose(const Json& json, const std::string& path, const std::string& where) {
  const Eigen::Vector3d t = RequireVector<3>(RequireField(json, "translation", path, where), path,
                                             where + ".translation");
  const Eigen::Vector4d q =
      RequireVector<4>(RequireField(json, "rotation", path, where), path, where + ".rotation");
  const Eigen::Vector3d s =
      RequireVector<3>(RequireField(json, "scale", path, where), path, where + ".scale");
  CAOA_CHECK_INPUT(q.norm() > 0.0, path, where << ".rotation: zero quaternion");
  return Pose9::FromWxyz(t, {q[0], q[1], q[2], q[3]}, s);
}

double OptionalNumber(const Json& object, const char* key, const std::string& path,
                      const std::string& where, double fallback) {
  if (!object.contains(key)) return fallback;
  return RequireNumber(object[key], path, where + "." + key);
}

std::string ResultSettingString(const Json& settings, const char* key) {
  if (!settings.is_object() || !settings.contains(key) || !settings[key].is_string()) return "";
  return settings[key].get<std::string>();
}

}  // namespace

SceneAlignment ReadSceneAlignmentJson(const std::string& path, std::string* method,
                                      std::string* settings_json) {
  const Json document = ReadJsonFile(path);
  CAOA_CHECK_INPUT(document.is_object(), path, "expected a JSON object");
  SceneAlignment alignment;
  alignment.scan_id = RequireString(RequireField(document, "scan_id", path, ""), path, "scan_id");
  if (method != nullptr) {
    *method = RequireString(RequireField(document, "method", path, ""), path, "method");
  }
  if (settings_json != nullptr) {
    *settings_json = document.contains("settings") ? document["settings"].dump() : "";
  }
  const Json& objects = RequireField(document, "objects", path, "");
  CAOA_CHECK_INPUT(objects.is_array(), path, "objects: expected an array");
  for (size_t i = 0; i < objects.size(); ++i) {
    const Json& o = objects[i];
    const std::string where = StrCat("objects[", i, "]");
    CAOA_CHECK_INPUT(o.is_object(), path, where << ": expected an object");
    ObjectAlignment object;
    object.instance_id =
        RequireInt(RequireField(o, "instance_id", path, where), path, where + ".instance_id");
    object.label = RequireString(RequireField(o, "label", path, where), path, where + ".label");
    object.catid_cad =
        RequireString(RequireField(o, "catid_cad", path, where), path, where + ".catid_cad");
    object.id_cad = RequireString(RequireField(o, "id_cad", path, where), path, where + ".id_cad");
    CAOA_CHECK_INPUT(!object.catid_cad.empty() && !object.id_cad.empty(), path,
                     where << ": empty model id");
    const std::string sym =
        RequireString(RequireField(o, "sym", path, where), path, where + ".sym");
    try {
      object.symmetry = ParseSymmetry(sym);
    } catch (const Error& error) {
      throw InputError(path, where + ".sym: " + error.what());
    }
    object.scan_from_cad =
        ReadPose(RequireField(o, "scan_from_cad", path, where), path, where + ".scan_from_cad");
    object.benchmark_pose =
        ReadPose(RequireField(o, "benchmark_pose", path, where), path, where + ".benchmark_pose");
    if (o.contains("network_pose")) {
      object.network_pose = ReadPose(o["network_pose"], path, where + ".network_pose");
    }
    object.retrieval_similarity = OptionalNumber(o, "retrieval_similarity", path, where, 0.0);
    object.confidence = OptionalNumber(o, "mask_confidence", path, where, 1.0);
    object.registration_fitness = OptionalNumber(o, "registration_fitness", path, where, 0.0);
    object.refinement_score = OptionalNumber(o, "refinement_score", path, where, 0.0);
    object.models_tried = static_cast<int>(OptionalNumber(o, "models_tried", path, where, 1));
    object.num_object_points =
        static_cast<int>(OptionalNumber(o, "num_object_points", path, where, 0));
    object.num_context_points =
        static_cast<int>(OptionalNumber(o, "num_context_points", path, where, 0));
    if (o.contains("fallback")) {
      CAOA_CHECK_INPUT(o["fallback"].is_boolean(), path, where << ".fallback: expected a boolean");
      object.fallback = o["fallback"].get<bool>();
    }
    if (o.contains("cad_center")) {
      object.cad_center = RequireVector<3>(o["cad_center"], path, where + ".cad_center");
    }
    alignment.objects.push_back(std::move(object));
  }
  return alignment;
}

namespace {

// The benchmark's verdict on each prediction row of one scan, and the annotated model it is shown
// against: the model the benchmark matched it to (counted), else the nearest (translation)
// annotated model of its benchmark class, whose errors then say why it did not count.
struct RowTruth {
  int model_index = -1;
  bool counted = false;
  AlignmentErrors errors;
};

std::vector<RowTruth> TruthOfRows(const ScanAnnotation& annotation,
                                  const std::vector<PredictionRow>& rows,
                                  const SceneAlignment& alignment, const BenchmarkOptions& options,
                                  std::vector<bool>* model_aligned) {
  const BenchmarkResult result =
      EvaluateBenchmark({annotation}, AppearancesFromAnnotations({annotation}),
                        {{annotation.id_scan, rows}}, options);
  std::vector<Pose9> truth;
  for (const AlignedModel& model : annotation.aligned_models) {
    truth.push_back(BenchmarkPoseInScan(annotation.world_from_scan, model));
  }
  model_aligned->assign(annotation.aligned_models.size(), false);
  std::vector<RowTruth> out(rows.size());
  for (const GroundTruthOutcome& outcome : result.outcomes) {
    if (!outcome.aligned || outcome.prediction_index < 0 ||
        outcome.prediction_index >= static_cast<int>(rows.size())) {
      continue;
    }
    (*model_aligned)[outcome.model_index] = true;
    out[outcome.prediction_index].model_index = outcome.model_index;
    out[outcome.prediction_index].counted = true;
  }
  for (size_t r = 0; r < rows.size(); ++r) {
    RowTruth& row_truth = out[r];
    if (row_truth.model_index < 0) {
      const BenchmarkClass row_class = BenchmarkClassOfSynset(rows[r].catid_cad);
      double best = std::numeric_limits<double>::infinity();
      for (size_t m = 0; m < truth.size(); ++m) {
        if (BenchmarkClassOfSynset(annotation.aligned_models[m].catid_cad) != row_class) continue;
        const double distance = (rows[r].pose.translation - truth[m].translation).norm();
        if (distance < best) {
          best = distance;
          row_truth.model_index = static_cast<int>(m);
        }
      }
    }
    if (row_truth.model_index >= 0) {
      row_truth.errors = ComputeAlignmentErrors(rows[r].pose, truth[row_truth.model_index],
                                                alignment.objects[r].symmetry);
    }
  }
  return out;
}

Json ScoresJson(const ObjectAlignment& object) {
  return Json{{"retrieval_similarity", object.retrieval_similarity},
              {"mask_confidence", object.confidence},
              {"refinement_score", object.refinement_score},
              {"registration_fitness", object.registration_fitness},
              {"models_tried", object.models_tried},
              {"num_object_points", object.num_object_points},
              {"num_context_points", object.num_context_points}};
}

}  // namespace

std::string ViewerSceneJson(const std::string& result_dir, const std::string& scan_id,
                            const std::string& scan_path, CadPool& library,
                            const ScanAnnotation* annotation, const ViewJobOptions& options,
                            ViewerPage* page) {
  const std::string scan_dir = JoinPaths(result_dir, "scans/" + scan_id);
  const std::string json_path = JoinPaths(scan_dir, "alignment.json");
  CAOA_CHECK_INPUT(FileExists(json_path), json_path,
                   "no alignment of scan " << scan_id << " in this result");
  std::string method, settings_text;
  const SceneAlignment alignment = ReadSceneAlignmentJson(json_path, &method, &settings_text);
  CAOA_CHECK_INPUT(alignment.scan_id == scan_id, json_path,
                   "aligns scan " << alignment.scan_id << ", not " << scan_id);
  const Json settings =
      settings_text.empty() ? Json() : ParseJsonText(settings_text, json_path + " (settings)");
  const std::string masks = ResultSettingString(settings, "masks");
  double context_radius = 1.0;  // AlignerOptions::context_radius_m's default.
  bool with_context = true;
  if (settings.is_object()) {
    if (settings.contains("context_radius_m")) {
      context_radius =
          RequireNumber(settings["context_radius_m"], json_path, "settings.context_radius_m");
    }
    if (settings.contains("context") && settings["context"].is_boolean()) {
      with_context = settings["context"].get<bool>();
    }
  }

  // The prediction CSV is what the benchmark scores: its rows are the objects, in order.
  const std::string csv_path = JoinPaths(result_dir, "predictions/" + scan_id + ".csv");
  const std::vector<PredictionRow> rows = ReadPredictionCsv(csv_path);
  CAOA_CHECK_INPUT(rows.size() == alignment.objects.size(), csv_path,
                   rows.size() << " rows, but " << json_path << " has " << alignment.objects.size()
                               << " objects");
  for (size_t r = 0; r < rows.size(); ++r) {
    const ObjectAlignment& object = alignment.objects[r];
    CAOA_CHECK_INPUT(rows[r].catid_cad == object.catid_cad && rows[r].id_cad == object.id_cad,
                     csv_path,
                     "row " << r << " names " << rows[r].catid_cad << "_" << rows[r].id_cad
                            << ", alignment.json " << object.catid_cad << "_" << object.id_cad);
  }

  Json data = {{"format", "caoa-viewer-1"},
               {"scan_id", scan_id},
               {"method", method},
               {"masks", masks.empty() ? "unknown" : masks},
               {"library", library.root()},
               {"thresholds",
                {{"translation_m", options.thresholds.max_translation_m},
                 {"rotation_deg", options.thresholds.max_rotation_deg},
                 {"scale_percent", options.thresholds.max_scale_percent}}}};
  ViewerPage info;
  info.scan_id = scan_id;
  info.objects = static_cast<int>(alignment.objects.size());

  // The scan, and the masks' boxes when the result used the scan's own ground-truth masks.
  std::map<int, Aabb> mask_boxes;
  data["scan"] = nullptr;
  if (!scan_path.empty()) {
    const ScanNetScene scene = ReadScanInput(scan_path);
    CAOA_CHECK_INPUT(scene.scene_id == scan_id, scan_path,
                     "is scan " << scene.scene_id << ", not " << scan_id);
    // `caoa align` records "gt", `caoa benchmark-scan` "GT masks".
    const bool gt_masks = masks == "gt" || masks.rfind("GT masks", 0) == 0;
    if (gt_masks && !scene.instances.instances.empty()) {
      for (const ScanObject& object : ObjectsFromAggregation(scene.instances).objects) {
        Points points;
        for (const int v : object.vertices) {
          if (v >= 0 && static_cast<size_t>(v) < scene.mesh.vertices.size()) {
            points.push_back(scene.mesh.vertices[v]);
          }
        }
        if (!points.empty()) mask_boxes[object.instance_id] = Aabb::FromPoints(points);
      }
    }
    const TriangleMesh shown = DecimateForBrowser(scene.mesh, options.max_scan_faces);
    Json scan = MeshJson(shown, /*with_colors=*/true);
    scan["num_vertices"] = shown.vertices.size();
    scan["num_faces"] = shown.faces.size();
    scan["original_vertices"] = scene.mesh.vertices.size();
    scan["original_faces"] = scene.mesh.faces.size();
    data["scan"] = scan;
    info.has_scan = true;
    info.scan_faces = static_cast<int>(shown.faces.size());
    info.scan_original_faces = static_cast<int>(scene.mesh.faces.size());
  }

  std::vector<RowTruth> row_truth;
  std::vector<bool> model_aligned;
  if (annotation != nullptr) {
    row_truth = TruthOfRows(*annotation, rows, alignment, options.thresholds, &model_aligned);
  }

  PageModels models(&library);
  Json objects = Json::array();
  for (size_t r = 0; r < alignment.objects.size(); ++r) {
    const ObjectAlignment& object = alignment.objects[r];
    const std::string key = object.catid_cad + "_" + object.id_cad;
    const Rgb color = PaletteColor(static_cast<int>(r));
    Json o = {{"row", r},
              {"instance_id", object.instance_id},
              {"label", object.label},
              {"category", BenchmarkClassName(BenchmarkClassOfSynset(object.catid_cad))},
              {"catid_cad", object.catid_cad},
              {"id_cad", object.id_cad},
              {"sym", SymmetryLabel(object.symmetry)},
              {"fallback", object.fallback},
              {"color", {color.r, color.g, color.b}},
              {"scores", ScoresJson(object)},
              {"model", key},
              {"has_mesh", false},
              {"matrix", MatrixJson(object.scan_from_cad.Matrix())},
              {"completion", nullptr},
              {"context_box", nullptr},
              {"truth", nullptr}};
    const Eigen::Matrix4d scan_from_cad = object.scan_from_cad.Matrix();
    o["has_mesh"] = models.Use(key);
    const CadModel* model = models.Model(key);

    const std::string completion_path =
        JoinPaths(scan_dir, StrCat("completed/instance_", object.instance_id, ".ply"));
    if (FileExists(completion_path)) {
      const PointCloud cloud = ReadPlyPointCloud(completion_path);
      o["completion"] = {{"points", EncodePoints(cloud.points)}, {"count", cloud.points.size()}};
    }
    if (with_context) {
      const auto mask = mask_boxes.find(object.instance_id);
      if (mask != mask_boxes.end()) {
        o["context_box"] = {{"corners", AabbCorners(mask->second.GrownBy(context_radius))},
                            {"source", "mask"}};
      } else if (model != nullptr) {
        Aabb box;
        for (const Vector3f& c : BoxCorners(scan_from_cad, model->bbox_center.cast<double>(),
                                            model->bbox_half_extent.cast<double>())) {
          box.Extend(c);
        }
        o["context_box"] = {{"corners", AabbCorners(box.GrownBy(context_radius))},
                            {"source", "model"}};
      }
    }
    if (annotation != nullptr && row_truth[r].model_index >= 0) {
      const RowTruth& t = row_truth[r];
      const BenchmarkOptions& th = options.thresholds;
      o["truth"] = {{"model_index", t.model_index},
                    {"model", annotation->aligned_models[t.model_index].Key()},
                    {"counted", t.counted},
                    {"errors",
                     {{"translation_m", t.errors.translation_m},
                      {"rotation_deg", t.errors.rotation_deg},
                      {"scale_percent", t.errors.scale_percent}}},
                    {"pass",
                     {{"translation", t.errors.translation_m <= th.max_translation_m},
                      {"rotation", t.errors.rotation_deg <= th.max_rotation_deg},
                      {"scale", t.errors.scale_percent <= th.max_scale_percent}}}};
    }
    objects.push_back(std::move(o));
  }
  data["objects"] = std::move(objects);

  data["ground_truth"] = nullptr;
  if (annotation != nullptr) {
    Json truth_models = Json::array();
    int aligned = 0;
    const Eigen::Matrix4d scan_from_world = annotation->world_from_scan.InverseMatrix();
    for (size_t m = 0; m < annotation->aligned_models.size(); ++m) {
      const AlignedModel& truth = annotation->aligned_models[m];
      int prediction_row = -1;
      for (size_t r = 0; r < row_truth.size(); ++r) {
        if (row_truth[r].counted && row_truth[r].model_index == static_cast<int>(m)) {
          prediction_row = static_cast<int>(r);
        }
      }
      aligned += model_aligned[m] ? 1 : 0;
      const Eigen::Matrix4d scan_from_cad = scan_from_world * truth.world_from_cad.Matrix();
      Json g = {{"model_index", m},
                {"model", truth.Key()},
                {"category", BenchmarkClassName(BenchmarkClassOfSynset(truth.catid_cad))},
                {"sym", SymmetryLabel(truth.sym)},
                {"aligned", static_cast<bool>(model_aligned[m])},
                {"prediction_row", prediction_row}};
      g["matrix"] = MatrixJson(scan_from_cad);
      g["has_mesh"] = models.Use(truth.Key());
      if (!g["has_mesh"].get<bool>()) {
        g["box_corners"] = CornersJson(BoxCorners(scan_from_cad, truth.center, truth.bbox));
      }
      truth_models.push_back(std::move(g));
    }
    data["ground_truth"] = {{"aligned", aligned}, {"models", std::move(truth_models)}};
    info.has_ground_truth = true;
    info.ground_truth_models = static_cast<int>(annotation->aligned_models.size());
    info.ground_truth_aligned = aligned;
  }
  data["models"] = std::move(models.json());
  if (page != nullptr) *page = info;
  return data.dump();
}

std::string ViewerPageHtml(const std::string& title, const std::string& data_json,
                           const std::string& script) {
  // "</" cannot end the data's element once written as "<\/" (the same string in JSON).
  std::string data;
  data.reserve(data_json.size());
  for (size_t i = 0; i < data_json.size(); ++i) {
    data += data_json[i];
    if (data_json[i] == '<' && i + 1 < data_json.size() && data_json[i + 1] == '/') data += '\\';
  }
  std::string escaped_title;
  for (const char c : title) {
    if (c == '<')
      escaped_title += "&lt;";
    else if (c == '>')
      escaped_title += "&gt;";
    else if (c == '&')
      escaped_title += "&amp;";
    else
      escaped_title += c;
  }
  static const char kHead[] = R"html(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="caoa view">
<title>)html";
  static const char kStyle[] = R"html(</title>
<style>
html, body { margin: 0; height: 100%; font: 13px/1.35 system-ui, sans-serif; color: #222; }
#view { position: absolute; inset: 0; }
#view canvas { display: block; }
.panel { position: absolute; background: rgba(255, 255, 255, 0.92); border: 1px solid #bbb;
         border-radius: 4px; padding: 6px 9px; box-shadow: 0 1px 4px rgba(0, 0, 0, 0.15); }
#summary { top: 8px; left: 8px; right: 8px; font-weight: 600; }
#layers { top: 44px; left: 8px; display: flex; flex-direction: column; gap: 2px; }
#objects { top: 170px; left: 8px; max-height: calc(100% - 188px); overflow-y: auto;
           min-width: 150px; }
#object-list { list-style: none; margin: 0; padding: 0; }
#object-list li { cursor: pointer; padding: 1px 3px; }
#object-list li.selected { background: #e4ecf7; }
#object-panel { top: 44px; right: 8px; width: 330px; max-height: calc(100% - 62px);
                overflow-y: auto; }
#object-panel h2 { margin: 0 0 4px; font-size: 15px; }
#object-panel h3 { margin: 8px 0 2px; font-size: 13px; }
#object-panel td { padding: 1px 6px 1px 0; vertical-align: top; }
#object-panel td:first-child { white-space: nowrap; color: #555; }
#object-panel td:last-child { word-break: break-all; }
.swatch { display: inline-block; width: 11px; height: 11px; margin-right: 5px;
          border: 1px solid #555; vertical-align: -1px; }
.pass { color: #1a9641; font-weight: 600; }
.fail { color: #d7191c; font-weight: 600; }
</style>
</head>
<body>
<div id="view"></div>
<div id="summary" class="panel"></div>
<div id="layers" class="panel"></div>
<div id="objects" class="panel"><ul id="object-list"></ul></div>
<div id="object-panel" class="panel" hidden></div>
<script id="caoa-data" type="application/json">)html";
  static const char kScript[] = R"html(</script>
<script>
)html";
  static const char kTail[] = R"html(
</script>
</body>
</html>
)html";
  return StrCat(kHead, escaped_title, kStyle, data, kScript, script, kTail);
}

std::string ViewJobReport::Summary() const {
  std::string out;
  for (const ViewerPage& page : pages) {
    out += StrCat(page.path, ": ", page.objects, " objects");
    if (page.has_scan)
      out += StrCat(", scan ", page.scan_faces, " of ", page.scan_original_faces, " faces");
    if (page.has_ground_truth) {
      out += StrCat(", ", page.ground_truth_aligned, " of ", page.ground_truth_models,
                    " annotated objects aligned");
    }
    out += StrCat(" (", (page.bytes + 512 * 1024) / (1024 * 1024), " MB)\n");
  }
  for (const std::string& warning : warnings) out += "warning: " + warning + "\n";
  return out;
}

ViewJobReport RunViewJob(const ViewJobOptions& options) {
  options.Check();
  const std::string script = ViewerScriptText();
  if (script.empty()) {
    throw Error(
        "this caoa was built without the viewer's script: run `npm ci` in web/ (scripts/setup.sh "
        "does), then configure and build again");
  }
  ViewJobReport report;
  // Which scans: those given (with their meshes), else every aligned scan of the result.
  std::vector<std::pair<std::string, std::string>> scans;  // Id, scan path ("" = none).
  if (!options.scans.empty()) {
    for (const std::string& path : ExpandScanPaths(options.scans)) {
      scans.emplace_back(ScanIdOfInput(path), path);
    }
  } else {
    for (const std::string& dir : ListDirectories(JoinPaths(options.result_dir, "scans"))) {
      if (FileExists(JoinPaths(dir, "alignment.json"))) scans.emplace_back(Basename(dir), "");
    }
  }
  CAOA_CHECK_INPUT(!scans.empty(), JoinPaths(options.result_dir, "scans"), "no aligned scans");

  std::string library = options.library;
  if (library.empty()) {
    const std::string summary = JoinPaths(options.result_dir, "summary.json");
    CAOA_CHECK_INPUT(FileExists(summary), summary,
                     "not found: give the CAD library with --library");
    const Json json = ReadJsonFile(summary);
    library = json.is_object() && json.contains("settings")
                  ? ResultSettingString(json["settings"], "library")
                  : "";
    CAOA_CHECK_INPUT(!library.empty(), summary, "names no library: give it with --library");
    CAOA_CHECK_INPUT(DirectoryExists(library), summary,
                     "names the library " << library
                                          << ", which is not there (from this folder): give it "
                                             "with --library");
  }
  CadPool pool(library);

  std::map<std::string, ScanAnnotation> annotations;
  if (!options.annotation.empty()) {
    for (ScanAnnotation& scan : ReadScanAnnotations(options.annotation)) {
      const std::string id = scan.id_scan;
      annotations.emplace(id, std::move(scan));
    }
  }
  const std::string out_dir =
      options.out_dir.empty() ? JoinPaths(options.result_dir, "view") : options.out_dir;
  CreateDirectories(out_dir);
  for (const auto& [scan_id, scan_path] : scans) {
    const ScanAnnotation* annotation = nullptr;
    if (!options.annotation.empty()) {
      const auto it = annotations.find(scan_id);
      if (it != annotations.end()) {
        annotation = &it->second;
      } else {
        report.warnings.push_back(options.annotation + " has no annotation of " + scan_id +
                                  ": its page has no ground truth");
      }
    }
    ViewerPage page;
    const std::string data =
        ViewerSceneJson(options.result_dir, scan_id, scan_path, pool, annotation, options, &page);
    const std::string html = ViewerPageHtml("caoa view: " + scan_id, data, script);
    page.path = JoinPaths(out_dir, scan_id + ".html");
    page.bytes = html.size();
    WriteFileAtomic(page.path, html);
    report.pages.push_back(page);
  }
  for (const auto& [key, reason] : pool.failures()) {
    report.warnings.push_back("model " + key + " not shown: " + reason);
  }
  return report;
}

}  // namespace caoa
