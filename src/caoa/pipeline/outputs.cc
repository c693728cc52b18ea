#include "caoa/pipeline/outputs.h"

#include <cstdio>

#include "caoa/io/categories.h"
#include "caoa/io/json.h"
#include "caoa/io/ply.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/render/color.h"
#include "caoa/render/montage.h"
#include "caoa/render/raster.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {

namespace {

Json PoseJson(const Pose9& pose) {
  const std::array<double, 4> q = pose.RotationWxyz();
  return Json{{"translation", {pose.translation.x(), pose.translation.y(), pose.translation.z()}},
              {"rotation", {q[0], q[1], q[2], q[3]}},
              {"scale", {pose.scale.x(), pose.scale.y(), pose.scale.z()}}};
}

Rgb ObjectColor(size_t index) { return PaletteColor(static_cast<int>(index)); }

}  // namespace

std::string SceneAlignmentJson(const SceneAlignment& alignment, const std::string& method,
                               const Json& settings) {
  Json objects = Json::array();
  for (const ObjectAlignment& object : alignment.objects) {
    objects.push_back(
        {{"instance_id", object.instance_id},
         {"label", object.label},
         {"category", BenchmarkClassName(BenchmarkClassOfSynset(object.catid_cad))},
         {"catid_cad", object.catid_cad},
         {"id_cad", object.id_cad},
         {"sym", SymmetryLabel(object.symmetry)},
         {"retrieval_similarity", object.retrieval_similarity},
         {"mask_confidence", object.confidence},
         {"registration_fitness", object.registration_fitness},
         {"num_object_points", object.num_object_points},
         {"num_context_points", object.num_context_points},
         {"scan_from_cad", PoseJson(object.scan_from_cad)},
         {"benchmark_pose", PoseJson(object.benchmark_pose)},
         {"network_pose", PoseJson(object.network_pose)},
         {"refinement_score", object.refinement_score},
         {"models_tried", object.models_tried},
         {"fallback", object.fallback},
         {"cad_center", {object.cad_center.x(), object.cad_center.y(), object.cad_center.z()}}});
  }
  Json skipped = Json::array();
  for (const SkippedObject& s : alignment.skipped) {
    skipped.push_back({{"instance_id", s.instance_id}, {"label", s.label}, {"reason", s.reason}});
  }
  const StageSeconds& t = alignment.seconds;
  const Json document = {{"scan_id", alignment.scan_id},
                         {"method", method},
                         {"objects", objects},
                         {"skipped", skipped},
                         {"seconds",
                          {{"extraction", t.extraction},
                           {"completion", t.completion},
                           {"retrieval", t.retrieval},
                           {"symmetry", t.symmetry},
                           {"alignment", t.alignment},
                           {"refinement", t.refinement},
                           {"total", t.total}}}};
  if (!settings.is_null()) document["settings"] = settings;
  return document.dump(1);
}

namespace {

// The retrieved model's mesh moved into the scan frame; false when the model cannot be read.
bool PosedModelMesh(const ObjectAlignment& object, CadPool& library, TriangleMesh* mesh) {
  const CadModel* model = library.Model(object.catid_cad + "_" + object.id_cad);
  if (model == nullptr) return false;
  *mesh = model->mesh;
  TransformMesh(object.scan_from_cad.Matrix(), mesh);
  return true;
}

}  // namespace

TriangleMesh MergeAlignedModels(const SceneAlignment& alignment, CadPool& library) {
  TriangleMesh merged;
  for (size_t i = 0; i < alignment.objects.size(); ++i) {
    TriangleMesh mesh;
    if (!PosedModelMesh(alignment.objects[i], library, &mesh)) continue;
    const Rgb color = ObjectColor(i);
    mesh.vertex_colors.assign(mesh.vertices.size(),
                              Vector3f(color.r / 255.0f, color.g / 255.0f, color.b / 255.0f));
    merged.Append(mesh);
  }
  return merged;
}

Image RenderSceneAlignment(const SceneAlignment& alignment, const TriangleMesh& scan_mesh,
                           CadPool& library, int panel_width) {
  CAOA_CHECK(!scan_mesh.vertices.empty()) << "cannot render an empty scan";
  RenderScene scan_scene, completion_scene, cad_scene;
  if (scan_mesh.vertex_colors.size() == scan_mesh.vertices.size() && !scan_mesh.faces.empty()) {
    scan_scene.AddMeshWithVertexColors(scan_mesh);
  } else if (!scan_mesh.faces.empty()) {
    scan_scene.AddMesh(scan_mesh, colors::kGray);
  } else {
    scan_scene.AddPoints(scan_mesh.vertices, colors::kGray, 1.0f);
  }
  completion_scene.AddPoints(scan_mesh.vertices, colors::kLightGray, 1.0f);
  cad_scene.AddPoints(scan_mesh.vertices, colors::kLightGray, 1.0f);
  for (size_t i = 0; i < alignment.objects.size(); ++i) {
    const ObjectAlignment& object = alignment.objects[i];
    if (!object.completed.empty())
      completion_scene.AddPoints(object.completed, ObjectColor(i), 1.2f);
    TriangleMesh mesh;
    if (PosedModelMesh(object, library, &mesh)) cad_scene.AddMesh(mesh, ObjectColor(i));
  }
  const Aabb bounds = Aabb::FromPoints(scan_mesh.vertices);
  const Camera camera = AutoFrame(bounds, 30.0f, 65.0f, panel_width, panel_width * 3 / 4);
  MontageOptions montage;
  montage.title = StrCat(alignment.scan_id, ": ", alignment.objects.size(), " aligned objects");
  return Compose(
      {scan_scene.Render(camera), completion_scene.Render(camera), cad_scene.Render(camera)},
      {"scan", "completions (CAPCM)", "aligned CAD models"}, montage);
}

SceneOutputPaths WriteSceneAlignment(const std::string& out_dir, const SceneAlignment& alignment,
                                     const TriangleMesh& scan_mesh, CadPool& library,
                                     const std::string& method, const SceneOutputOptions& options) {
  CAOA_CHECK_INPUT(!alignment.scan_id.empty(), out_dir, "scan without an id");
  const std::string scan_dir = JoinPaths(out_dir, "scans/" + alignment.scan_id);
  CreateDirectories(scan_dir);
  CreateDirectories(JoinPaths(out_dir, "predictions"));
  SceneOutputPaths paths;
  // An alignment.json of an earlier run must not mark this scan complete while its other files
  // are being replaced: a kill before the new one is written leaves the scan to --resume.
  std::remove(JoinPaths(scan_dir, "alignment.json").c_str());

  std::vector<PredictionRow> rows;
  for (const ObjectAlignment& object : alignment.objects) {
    PredictionRow row;
    row.catid_cad = object.catid_cad;
    row.id_cad = object.id_cad;
    row.pose = object.benchmark_pose;
    rows.push_back(row);
  }
  paths.csv = JoinPaths(out_dir, "predictions/" + alignment.scan_id + ".csv");
  WritePredictionCsv(paths.csv, rows);

  if (options.write_completions) {
    for (const ObjectAlignment& object : alignment.objects) {
      if (object.completed.empty()) continue;
      CreateDirectories(JoinPaths(scan_dir, "completed"));
      PointCloud cloud;
      cloud.points = object.completed;
      WritePlyPointCloud(
          JoinPaths(scan_dir, StrCat("completed/instance_", object.instance_id, ".ply")), cloud);
    }
  }
  if (options.write_scene_mesh) {
    paths.scene_mesh = JoinPaths(scan_dir, "aligned_cad.ply");
    WritePlyMesh(paths.scene_mesh, MergeAlignedModels(alignment, library));
  }
  if (options.write_render && !scan_mesh.vertices.empty()) {
    paths.render = JoinPaths(scan_dir, "render.png");
    WritePng(paths.render,
             RenderSceneAlignment(alignment, scan_mesh, library, options.render_width));
  }
  // Last, so that a scan folder with alignment.json is complete (resume relies on it).
  paths.json = JoinPaths(scan_dir, "alignment.json");
  WriteFileAtomic(paths.json, SceneAlignmentJson(alignment, method, options.settings) + "\n");
  return paths;
}

}  // namespace caoa
